"""Materials: Blender materials to Fenestra's (Diffuse, Black, Glass, Emitter), from the Principled
BSDF (or a plain Diffuse, Glass or Emission shader) or from the Fenestra panel's override."""
from __future__ import annotations

from typing import Callable

from .. import materials as fxm

DEFAULT_REFLECTANCE = 0.8  # Blender's default surface and Principled base colour


def _input(node, *names):
    """The first of `names` that the node has as an input socket (names changed in Blender 4)."""
    for name in names:
        socket = node.inputs.get(name)
        if socket is not None:
            return socket
    return None


def _value(socket, default):
    if socket is None:
        return default
    value = socket.default_value
    try:
        return tuple(value)
    except TypeError:
        return float(value)


def _rgb(value) -> tuple[float, float, float]:
    if isinstance(value, float):
        return (value, value, value)
    return tuple(float(v) for v in value[:3])


def surface_shader(material):
    """The shader node linked to the active Material Output's Surface, or None."""
    tree = material.node_tree
    output = None
    try:
        output = tree.get_output_node("ALL")
    except (AttributeError, TypeError):
        pass
    if output is None:
        outputs = [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"]
        output = next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)
    if output is None:
        return None, "has no Material Output node"
    surface = output.inputs.get("Surface")
    if surface is None or not surface.is_linked:
        return None, "has nothing linked to the Material Output's Surface"
    node = surface.links[0].from_node
    while node.bl_idname == "NodeReroute" and node.inputs[0].is_linked:
        node = node.inputs[0].links[0].from_node
    return node, None


class MaterialConverter:
    """Converts each Blender material once per export and reports each problem once."""

    def __init__(self, warn: Callable[[str], None]):
        self._warn = warn
        self._cache: dict = {}

    def convert(self, material):
        key = None if material is None else material.original.name
        if key not in self._cache:
            self._cache[key] = self._convert(material)
        return self._cache[key]

    def _convert(self, material):
        if material is None:
            return fxm.Diffuse(DEFAULT_REFLECTANCE)
        problems: list[str] = []
        settings = material.fenestra
        kind, params = self._from_nodes(material, problems)
        if settings.type != "AUTO":
            kind = settings.type
        if settings.use_reflectance:
            params["reflectance"] = tuple(settings.reflectance)
        if problems and settings.type == "AUTO":
            self._warn(f"material '{material.name}': " + "; ".join(problems))
        if kind == "BLACK":
            return fxm.Black()
        if kind == "GLASS":
            ior = params.get("ior", settings.ior) if settings.type == "AUTO" else settings.ior
            return fxm.Glass(ior, settings.transmissivity)
        if kind == "EMITTER":
            colour = params.get("emission", (1.0, 1.0, 1.0))
            luminance = tuple(c * settings.emission_luminance for c in colour)
            reflectance = params.get("reflectance", (0.0, 0.0, 0.0))
            return fxm.Emitter(luminance, reflectance)
        return fxm.Diffuse(params.get("reflectance", _rgb(tuple(material.diffuse_color))))

    @staticmethod
    def _from_nodes(material, problems: list[str]) -> tuple[str, dict]:
        """(kind, parameters) read from the node tree; problems describe what was ignored."""
        viewport = _rgb(tuple(material.diffuse_color))
        if not material.use_nodes or material.node_tree is None:
            problems.append("uses no nodes; mapped to Diffuse with its viewport colour")
            return "DIFFUSE", {"reflectance": viewport}
        node, why = surface_shader(material)
        if node is None:
            problems.append(f"{why}; mapped to Black")
            return "BLACK", {}

        def read(socket_names, default, what):
            socket = _input(node, *socket_names)
            if socket is not None and socket.is_linked:
                problems.append(f"the {what} input of '{node.name}' is linked (textures and "
                                f"node inputs are not supported); its own value is used")
            return _value(socket, default)

        kind_id = node.bl_idname
        if kind_id == "ShaderNodeBsdfPrincipled":
            base = _rgb(read(("Base Color",), (0.8, 0.8, 0.8, 1.0), "Base Color"))
            transmission = read(("Transmission", "Transmission Weight"), 0.0, "Transmission")
            ior = read(("IOR",), 1.45, "IOR")
            colour = _rgb(read(("Emission", "Emission Color"), (0.0, 0.0, 0.0, 1.0), "Emission"))
            strength = read(("Emission Strength",), 1.0, "Emission Strength")
            metallic = read(("Metallic",), 0.0, "Metallic")
            alpha = read(("Alpha",), 1.0, "Alpha")
            if metallic > 0:
                problems.append(f"Metallic {metallic:g} is ignored (diffuse only)")
            if alpha < 1:
                problems.append(f"Alpha {alpha:g} is ignored (opaque)")
            emission = tuple(c * strength for c in colour)
            if max(emission) > 0:
                return "EMITTER", {"emission": emission, "reflectance": base}
            if transmission >= 0.5:
                return "GLASS", {"ior": ior}
            return "DIFFUSE", {"reflectance": base}
        if kind_id == "ShaderNodeBsdfDiffuse":
            return "DIFFUSE", {"reflectance": _rgb(read(("Color",), (0.8,) * 4, "Color"))}
        if kind_id == "ShaderNodeBsdfGlass":
            return "GLASS", {"ior": read(("IOR",), 1.45, "IOR")}
        if kind_id == "ShaderNodeEmission":
            colour = _rgb(read(("Color",), (1.0,) * 4, "Color"))
            strength = read(("Strength",), 1.0, "Strength")
            return "EMITTER", {"emission": tuple(c * strength for c in colour)}
        problems.append(f"shader '{node.bl_label or node.name}' is not supported (use a "
                        f"Principled BSDF or the Fenestra material panel); mapped to Diffuse "
                        f"with the viewport colour")
        return "DIFFUSE", {"reflectance": viewport}
