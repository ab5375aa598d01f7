// tests/render/sphere_floor_scene.h: the small scene the merge and MPI tests
// render through the command line: a 6 x 6 floor, a unit sphere on it
// (rough, so paths bounce), a point light of `light` cd, a camera; as glTF
// text.
#pragma once

#include <string>
#include <vector>

#include "render/gltf_test_util.h"
#include "render/procedural.h"

namespace gltf_test {

inline std::string sphere_on_floor_json(float light = 40980.0f) {
  Doc d;
  d.add(d.materials, R"({"name":"floor","pbrMetallicRoughness":{"baseColorFactor":[0.6,0.6,0.6,1],)"
                     R"("metallicFactor":0,"roughnessFactor":1}})");
  d.add(d.materials, R"({"name":"ball","pbrMetallicRoughness":{"baseColorFactor":[0.7,0.3,0.2,1],)"
                     R"("metallicFactor":0,"roughnessFactor":0.4}})");
  d.triangle_mesh({-3, 0, 3, 3, 0, 3, 3, 0, -3, -3, 0, -3}, {0, 1, 2, 0, 2, 3}, 0, "floor");
  const odraz::scene::Primitive ball = odraz::render::procedural::sphere({0.0f, 1.0f, 0.0f}, 1.0f, 1, 12, 6);
  std::vector<float> pos;
  for (const auto& p : ball.positions) pos.insert(pos.end(), {p.x, p.y, p.z});
  d.triangle_mesh(pos, ball.indices, 1, "ball");
  d.add(d.lights, R"({"name":"bulb","type":"point","color":[1,0.9,0.8],"intensity":)" + std::to_string(light) + "}");
  d.add(d.cameras, R"({"name":"main","type":"perspective","perspective":{"yfov":0.7,"aspectRatio":1.5,"znear":0.01}})");
  d.add(d.nodes, R"({"name":"floor","mesh":0})");
  d.add(d.nodes, R"({"name":"ball","mesh":1})");
  d.add(d.nodes, R"({"name":"bulb","translation":[1.5,4,3],"extensions":{"KHR_lights_punctual":{"light":0}}})");
  d.add(d.nodes, R"({"name":"eye","translation":[0,1.2,5.5],"camera":0})");
  d.scenes = {R"({"nodes":[0,1,2,3]})"};
  d.extensions_used = {"KHR_lights_punctual"};
  return d.json();
}

}  // namespace gltf_test
