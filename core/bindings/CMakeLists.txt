pybind11_add_module(_core NO_EXTRAS module.cpp)
target_link_libraries(_core PRIVATE fenestra_core)
# The module lives inside the package, so `import fenestra` finds it from the source tree.
set_target_properties(_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_SOURCE_DIR}/python_addon/fenestra)
