#pragma once
#include <memory>
#include <optional>
#include <string>

#include "emission/emission_strategy.h"
#include "emission/light_sources.h"
#include "emission/portals.h"

namespace fenestra {

// The openings a session's light goes through, chosen once for the strategy and the tracer's
// bounces outside (transport/portal_bounce.h): for the portal strategies the marked faces, or,
// with none and `aim_at_glass`, the glass panes standing in for them; for the others the glass
// panes when `aim_at_glass`. Null or empty for none.
// Glass of more than kMaxGlassPanes triangles stands in for nothing.
std::shared_ptr<const Portals> openings_for(const std::string& emission, const Scene& scene,
                                            bool aim_at_glass);

// The strategy DESIGN.md names `name`; `defensive` is the fraction of rays emitted by
// `uniform` (unset: the strategy's default); the portal strategies emit through `openings`
// (openings_for). Throws std::invalid_argument for unknown names.
std::unique_ptr<EmissionStrategy> make_emission(const std::string& name,
                                                const LightSources& sources,
                                                std::optional<double> defensive,
                                                std::shared_ptr<const Portals> openings);

}  // namespace fenestra
