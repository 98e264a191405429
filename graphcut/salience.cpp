#include "graphcut/salience.hpp"

#include <fmt/format.h>

namespace skelseg {

const OptionKeys<SalienceOptions>& salience_keys() {
    using O = SalienceOptions;
    static const auto keys =
        OptionKeys<O>()
            .number("salience.min_area", &O::min_area, 0.0, 0.5,
                    "reject a part whose area is below this fraction of the mesh")
            .number("salience.min_protrusion", &O::min_protrusion, 0.0, 100.0,
                    "reject a part whose area / cut length^2 is below this")
            .number("salience.max_boundary_strength", &O::max_strength, -100.0, 100.0,
                    "reject a cut whose mean normalized kappa_min along the boundary is above this");
    return keys;
}

double protrusion(const Boundary& b) {
    return b.cut_length > 0 ? b.part_area / (b.cut_length * b.cut_length) : 0.0;
}

std::string salience_failure(const Boundary& b, double total_area, bool ring_cut, const SalienceOptions& o) {
    salience_keys().validate(o);
    if (b.part_area < o.min_area * total_area)
        return fmt::format("part too small: area fraction {:.4f} < salience.min_area", b.part_area / total_area);
    if (b.part_area > (1.0 - o.min_area) * total_area) return "rest too small";
    if (ring_cut) return {};
    if (protrusion(b) < o.min_protrusion)
        return fmt::format("part does not protrude: area / cut length^2 = {:.3f} < salience.min_protrusion",
                           protrusion(b));
    if (b.strength > o.max_strength)
        return fmt::format("weak boundary: mean normalized kappa_min {:.3f} > salience.max_boundary_strength",
                           b.strength);
    return {};
}

}  // namespace skelseg
