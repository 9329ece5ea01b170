#include "emission/emission_factory.h"

#include <stdexcept>
#include <utility>

#include "emission/adaptive_emission.h"
#include "emission/portal_adaptive_emission.h"
#include "emission/portal_emission.h"
#include "emission/uniform_emission.h"

namespace fenestra {

namespace {

struct Kind {
    const char* name;
    bool emits_through_portals;
};
constexpr Kind kStrategies[] = {
    {"uniform", false}, {"portal", true}, {"adaptive", false}, {"portal+adaptive", true}};

const Kind& kind_of(const std::string& name) {
    for (const Kind& k : kStrategies)
        if (name == k.name) return k;
    throw std::invalid_argument("unknown emission '" + name +
                                "': choose uniform, portal, adaptive or portal+adaptive");
}

}  // namespace

std::shared_ptr<const Portals> openings_for(const std::string& emission, const Scene& scene,
                                            bool aim_at_glass) {
    // The glass is counted before any panes are made: too much of it is not worth their
    // outdoor-side rays.
    const bool glass = aim_at_glass && glass_can_be_portals(scene);
    if (kind_of(emission).emits_through_portals)
        return std::make_shared<const Portals>(scene, glass && !has_portal_faces(scene)
                                                          ? PortalSource::GlassPanes
                                                          : PortalSource::FaceTags);
    return glass ? std::make_shared<const Portals>(scene, PortalSource::GlassPanes) : nullptr;
}

std::unique_ptr<EmissionStrategy> make_emission(const std::string& name,
                                                const LightSources& sources,
                                                std::optional<double> defensive,
                                                std::shared_ptr<const Portals> openings) {
    if (defensive && !(*defensive >= 0 && *defensive <= 1))
        throw std::invalid_argument("defensive fraction must be in [0, 1], got " +
                                    std::to_string(*defensive));
    kind_of(name);  // a clear error for unknown names
    if (name == "uniform") return std::make_unique<UniformEmission>(sources);
    if (name == "portal")
        return std::make_unique<PortalEmission>(
            sources, defensive.value_or(PortalEmission::kDefaultDefensive), std::move(openings));
    if (name == "adaptive")
        return std::make_unique<AdaptiveEmission>(
            sources, defensive.value_or(AdaptiveEmission::kDefaultDefensive),
            LearnedDensity::Settings{}, openings.get());
    if (name == "portal+adaptive")
        return std::make_unique<PortalAdaptiveEmission>(
            sources, defensive.value_or(PortalAdaptiveEmission::kDefaultDefensive),
            std::move(openings));
    throw std::logic_error("emission '" + name + "' is in kStrategies but not made here");
}

}  // namespace fenestra
