#pragma once
#include <memory>
#include <optional>
#include <string>

#include "emission/emission_strategy.h"
#include "emission/light_sources.h"

namespace fenestra {

// The strategy DESIGN.md names `name`; `defensive` is the fraction of rays emitted by
// `uniform` (unset: the strategy's default); `glass_when_unmarked` lets the portal strategies
// emit through the glass panes of a scene without portal faces. Throws std::invalid_argument
// for unknown names.
std::unique_ptr<EmissionStrategy> make_emission(const std::string& name,
                                                const LightSources& sources,
                                                std::optional<double> defensive,
                                                bool glass_when_unmarked);

}  // namespace fenestra
