// The cells of a box's six sides, each an n x n grid of quads with nodes
// shared along the edges (a closed surface): the lattice walk both scene
// generators of the benchmarks use (render_bench.cpp, shot_scene.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace peabody::bench {

// Calls node_at(l), once per lattice point l (0..n on each axis) on the
// box's surface, for the id of the node there; then cell(a, b, c, d, j, k)
// for every quad, its corners counter-clockwise seen from outside, (j, k)
// its place in its side's grid.
template <class NodeAt, class Cell>
void box_cells(uint32_t n, NodeAt&& node_at, Cell&& cell) {
    std::vector<uint32_t> lattice(static_cast<size_t>(n + 1) * (n + 1) * (n + 1), UINT32_MAX);
    auto node = [&](const std::array<uint32_t, 3>& l) {
        uint32_t& id = lattice[(static_cast<size_t>(l[0]) * (n + 1) + l[1]) * (n + 1) + l[2]];
        if (id == UINT32_MAX) id = node_at(l);
        return id;
    };
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            // Cells span the two following axes b, c, with e_b x e_c = e_axis:
            // in that order on the + side, reversed on the - side.
            const int b = (axis + 1) % 3, c = (axis + 2) % 3;
            for (uint32_t j = 0; j < n; ++j)
                for (uint32_t k = 0; k < n; ++k) {
                    auto at = [&](uint32_t jb, uint32_t kc) {
                        std::array<uint32_t, 3> l{};
                        l[axis] = side ? n : 0;
                        l[b] = jb;
                        l[c] = kc;
                        return node(l);
                    };
                    // One declaration, so the nodes are numbered in this
                    // order (a function's arguments have none).
                    const uint32_t p = at(j, k), q = side ? at(j + 1, k) : at(j, k + 1), r = at(j + 1, k + 1),
                                   s = side ? at(j, k + 1) : at(j + 1, k);
                    cell(p, q, r, s, j, k);
                }
        }
}

}  // namespace peabody::bench
