// The render target's oracles: what src/render's headers and
// docs/rendering.md promise of the meshes, instances and film of a render.
// Each aborts through PEABODY_FUZZ_CHECK (fuzz_support.h) when a promise
// breaks.
#pragma once

#include <vector>

#include "core/pose_view.h"
#include "render/embree_scene.h"
#include "render/film.h"
#include "render/render_mesh.h"
#include "render/shading.h"

namespace peabody::fuzz {

// A mesh built from `psurf` (render_mesh.h, triangulate.h): consistent
// arrays; every triangle made of three vertices of the non-degenerate face
// it names, at most n - 2 of them per face of n vertices, with that face's
// attribute; the node colours carried over; the bounds holding every
// rendered node. Within the coordinates that can be ray-traced (beyond them
// the render is refused), every face and corner normal is finite and of unit
// length.
void check_render_mesh(const RenderMesh& mesh, const Psurf& psurf);

// The Embree scene built from a scene and moved to the pose `view` shows
// (embree_scene.h): one instance per segment whose psurf gives triangles, in
// scene order, each with its segment's materials and its 1-based id across
// the scene, where the pose puts its segment, its mesh checked as above; no
// triangles in meshes that nothing instances; one light per light of the
// pose, where and as the pose has it.
void check_embree_scene(const EmbreeScene& embree, const PoseView& view);

// How far the film's colours can reach, from the shading formula of
// docs/rendering.md "Shading" and the scene's colours.
struct ColourRange {
    // A bound on the magnitude of every colour channel of every layer: the
    // lights' colours times the largest kd + ks (times the largest falloff
    // scale), plus the largest ka times the lights' ambient colours, plus the
    // largest node colour. Infinite when a product overflows.
    double bound = 0;
    // The same for the albedo layer: the largest kd or node colour.
    double albedo_bound = 0;
    // Every light colour, ambient colour, material colour and node colour is
    // >= 0, so the formula can give no negative value.
    bool non_negative = true;
};
ColourRange colour_range(const EmbreeScene& embree, const std::vector<RenderLight>& lights, Falloff falloff);

// A film rendered with every AOV (film.h, docs/rendering.md "EXR layers"):
// sizes; alpha a whole number of samples over spp; where nothing was hit
// (alpha 0), black in every colour layer, no normal, Z +inf and ids 0; Z +inf
// exactly where the ids are 0, ids naming an instance of the scene; normals
// finite, no longer than the coverage; albedo finite. When the colours are
// bounded well within float: every colour channel finite, and beauty =
// ambient + unlit + the light layers to float rounding; unlit zero unless a
// node-coloured mesh is instanced, ambient and lights zero when only such
// meshes are. When no colour is negative, no colour channel is.
void check_film(const Film& film, const EmbreeScene& embree, const std::vector<RenderLight>& lights, int spp,
                const ColourRange& range);

}  // namespace peabody::fuzz
