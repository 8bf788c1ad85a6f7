#include "core/joint_loops.h"

#include <algorithm>
#include <numeric>
#include <string>

#include <fmt/format.h>

namespace peabody {

namespace {

// 'a', 'b' and 'c'. A loop can be as long as the figure, so past `shown`
// names the rest are counted: a message, not a listing of the file.
std::string quoted_list(const std::vector<std::string>& names) {
    constexpr size_t shown = 10;
    std::string s;
    const size_t listed = names.size() > shown ? shown : names.size();
    for (size_t i = 0; i < listed; ++i) {
        if (i > 0) s += (i + 1 == names.size()) ? " and " : ", ";
        s += "'" + names[i] + "'";
    }
    if (listed < names.size()) s += fmt::format(" and {} more", names.size() - listed);
    return s;
}

}  // namespace

std::vector<uint8_t> find_joint_loops(const Figure& f, DiagnosticSink& sink) {
    const size_t n = f.segments.size();
    std::vector<uint8_t> closes(f.joints.size(), 0);
    // A joint closes a loop when its two segments are already joined by the
    // joints declared before it (union-find over the segments); the others
    // make a forest.
    std::vector<size_t> group(n);
    std::iota(group.begin(), group.end(), size_t{0});
    auto find = [&](size_t s) {
        while (group[s] != s) s = group[s] = group[group[s]];
        return s;
    };
    struct Edge {
        size_t joint, other;
    };
    std::vector<std::vector<Edge>> tree(n);
    for (size_t j = 0; j < f.joints.size(); ++j) {
        const Joint& joint = f.joints[j];
        if (!joint.valid) continue;
        const auto from = static_cast<size_t>(joint.from_segment), to = static_cast<size_t>(joint.to_segment);
        const size_t a = find(from), b = find(to);
        if (a == b) {
            closes[j] = 1;
            continue;
        }
        group[a] = b;
        tree[from].push_back({j, to});
        tree[to].push_back({j, from});
    }
    if (std::find(closes.begin(), closes.end(), 1) == closes.end()) return closes;

    // Each tree of the forest rooted anywhere: the loop a closing joint makes
    // is the tree path between its segments, found by walking both ends up
    // to where they meet.
    constexpr size_t kNone = SIZE_MAX;
    std::vector<size_t> parent(n, kNone), parent_joint(n, kNone), depth(n, kNone);
    for (size_t root = 0; root < n; ++root) {
        if (depth[root] != kNone) continue;
        depth[root] = 0;
        std::vector<size_t> stack{root};
        while (!stack.empty()) {
            const size_t s = stack.back();
            stack.pop_back();
            for (const Edge& e : tree[s])
                if (depth[e.other] == kNone) {
                    depth[e.other] = depth[s] + 1;
                    parent[e.other] = s;
                    parent_joint[e.other] = e.joint;
                    stack.push_back(e.other);
                }
        }
    }
    for (size_t j = 0; j < f.joints.size(); ++j) {
        if (!closes[j]) continue;
        const Joint& joint = f.joints[j];
        // Segments from the closing joint's "to" side round to its "from" side.
        size_t u = static_cast<size_t>(joint.to_segment), v = static_cast<size_t>(joint.from_segment);
        std::vector<size_t> joints{j}, from_u, from_v;
        while (u != v) {
            if (depth[u] >= depth[v]) {
                from_u.push_back(u);
                joints.push_back(parent_joint[u]);
                u = parent[u];
            } else {
                from_v.push_back(v);
                joints.push_back(parent_joint[v]);
                v = parent[v];
            }
        }
        from_u.push_back(u);
        from_u.insert(from_u.end(), from_v.rbegin(), from_v.rend());
        std::sort(joints.begin(), joints.end());  // declaration order: the closing joint is last
        std::vector<std::string> joint_names, segment_names;
        for (size_t k : joints) joint_names.push_back(f.joints[k].name);
        for (size_t s : from_u) segment_names.push_back(f.segments[s].name);
        sink.error(joint.connect_loc, fmt::format("joints {} form a loop through segments {}; figures may not have "
                                                  "closed loops of joints (A.1.1.1)",
                                                  quoted_list(joint_names), quoted_list(segment_names)));
    }
    return closes;
}

}  // namespace peabody
