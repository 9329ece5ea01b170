#include "emission/emission_factory.h"

#include <stdexcept>

#include "emission/adaptive_emission.h"
#include "emission/portal_adaptive_emission.h"
#include "emission/portal_emission.h"
#include "emission/uniform_emission.h"

namespace fenestra {

std::unique_ptr<EmissionStrategy> make_emission(const std::string& name,
                                                const LightSources& sources,
                                                std::optional<double> defensive,
                                                bool glass_when_unmarked) {
    if (defensive && !(*defensive >= 0 && *defensive <= 1))
        throw std::invalid_argument("defensive fraction must be in [0, 1], got " +
                                    std::to_string(*defensive));
    if (name == "uniform") return std::make_unique<UniformEmission>(sources);
    if (name == "portal")
        return std::make_unique<PortalEmission>(
            sources, defensive.value_or(PortalEmission::kDefaultDefensive), glass_when_unmarked);
    if (name == "adaptive")
        return std::make_unique<AdaptiveEmission>(
            sources, defensive.value_or(AdaptiveEmission::kDefaultDefensive));
    if (name == "portal+adaptive")
        return std::make_unique<PortalAdaptiveEmission>(
            sources, defensive.value_or(PortalAdaptiveEmission::kDefaultDefensive),
            glass_when_unmarked);
    throw std::invalid_argument("unknown emission '" + name +
                                "': choose uniform, portal, adaptive or portal+adaptive");
}

}  // namespace fenestra
