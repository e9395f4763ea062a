// The renderer's params (RenderConfig's fields), declared once for every node that draws a scene:
// scene.Render (its options are a RenderConfig) and the crop nodes (theirs hold one).
#pragma once

#include <cmpflow/contract.hpp>

#include "cmpflow/scene/renderer.hpp"

namespace cmpflow::scene {

// `ref(&RenderConfig::member)` gives the node's FieldRef to that member of its options.
template <class Ref>
Contract& render_params(Contract& c, Ref ref) {
  return c
      .param("supersample", ref(&RenderConfig::supersample), 1, 4,
             "render this many times larger, then area-reduce")
      .param("light_jitter", ref(&RenderConfig::light_jitter), 0.0, 0.5,
             "relative brightness / light direction jitter")
      .param("colour_jitter", ref(&RenderConfig::colour_jitter), 0.0, 0.5,
             "relative per-object colour jitter")
      .param("noise", ref(&RenderConfig::noise), 0.0, 50.0, "sensor noise sd (8-bit levels)")
      .param("shadows", ref(&RenderConfig::shadows), "soft cast shadows on the table");
}

}  // namespace cmpflow::scene
