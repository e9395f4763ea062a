// The crop nodes' registration (crop_nodes.cpp), called by the scene plugin's entry (nodes.cpp).
#pragma once

#include <cmpflow/plugin.hpp>

namespace cmpflow::scene {

void register_crop_nodes(Registrar& r);  // scene.RenderCrops, scene.RenderCrop

}  // namespace cmpflow::scene
