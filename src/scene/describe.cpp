// scene/describe.cpp: the `odraz info` text.
#include "scene/describe.h"

#include <cstdio>
#include <sstream>

namespace odraz::scene {

namespace {

std::string fmt(float x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", double(x));
  return buf;
}

std::string fmt(Vec3 v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", double(v.x), double(v.y), double(v.z));
  return buf;
}

const char* light_type(PunctualLight::Type t) {
  switch (t) {
    case PunctualLight::Type::Point: return "point";
    case PunctualLight::Type::Spot: return "spot";
    default: return "directional";
  }
}

}  // namespace

std::string material_model(const Material& m) {
  if (!m.lobe.empty()) return "lobe " + m.lobe + " (ODRAZ_materials_bsdf)";
  std::string features;
  auto add = [&](const char* f) { features += (features.empty() ? "" : ", ") + std::string(f); };
  if (m.transmission > 0.0f) add(m.has_volume ? "transmission, volume" : "transmission, thin-walled");
  if (m.anisotropy_strength > 0.0f) add("anisotropy");
  if (m.dispersion > 0.0f) add("dispersion");
  if (m.clearcoat > 0.0f) add("clearcoat");
  if (m.sheen_color != Spectrum(0.0f)) add("sheen");
  if (m.diffuse_transmission > 0.0f) add("diffuse transmission");
  for (const std::string& e : m.extensions) {
    if (e == "KHR_materials_specular") add("specular");
    if (e == "KHR_materials_ior") add(("ior " + fmt(m.ior)).c_str());
  }
  if (features.empty()) features = "metallic-roughness";
  return "core PBR (" + features + ")";
}

std::string describe(const Scene& s) {
  std::ostringstream os;
  os << "source: " << s.source_path << "\n";
  os << "scene: " << s.scene_index << (s.name.empty() ? "" : " \"" + s.name + "\"") << "\n";
  size_t prims = 0, colored = 0;
  for (const Mesh& m : s.meshes) {
    prims += m.primitives.size();
    for (const Primitive& p : m.primitives) colored += p.colors.empty() ? 0 : 1;
  }
  os << "meshes: " << s.meshes.size() << " (" << prims << " primitives"
     << (colored ? ", " + std::to_string(colored) + " with COLOR_0 vertex colours" : "") << ")\n";
  os << "triangles: " << s.unique_triangle_count() << " unique, " << s.instanced_triangle_count() << " instanced\n";
  os << "instances: " << s.instances.size() << "\n";
  os << "images: " << s.images.size() << "\n";

  os << "materials: " << s.materials.size() << "\n";
  for (size_t i = 0; i < s.materials.size(); ++i) {
    const Material& m = s.materials[i];
    os << "  " << i << " \"" << m.name << "\": " << material_model(m);
    if (!is_black(m.emissive) || m.emissive_texture.valid()) os << ", emissive " << fmt(m.emissive);
    os << "\n";
  }
  size_t emissive = 0;
  std::string emissive_names;
  for (const Material& m : s.materials)
    if (!is_black(m.emissive)) {
      ++emissive;
      emissive_names += (emissive_names.empty() ? "" : ", ") + ("\"" + m.name + "\"");
    }
  os << "emissive materials: " << emissive << (emissive ? " (" + emissive_names + ")" : "") << "\n";

  os << "lights: " << s.lights.size() << "\n";
  for (const PunctualLight& l : s.lights) {
    os << "  " << light_type(l.type) << " \"" << l.name << "\": intensity " << fmt(l.intensity)
       << (l.type == PunctualLight::Type::Directional ? " W/m^2" : " W/sr") << ", colour " << fmt(l.color);
    if (l.type != PunctualLight::Type::Directional) os << ", at " << fmt(l.position);
    if (l.type != PunctualLight::Type::Point) os << ", towards " << fmt(l.direction);
    os << "\n";
  }

  if (!s.variants.empty()) {
    os << "variants (KHR_materials_variants, --variant NAME): " << s.variants.size() << "\n";
    for (size_t i = 0; i < s.variants.size(); ++i)
      os << "  \"" << s.variants[i] << "\"" << (int(i) == s.variant ? " (loaded)" : "") << "\n";
  }
  os << "cameras: " << s.cameras.size() << "\n";
  for (const Camera& c : s.cameras) {
    os << "  \"" << c.name << "\": ";
    if (c.type == Camera::Type::Perspective) os << "perspective, yfov " << fmt(c.yfov) << " rad";
    else os << "orthographic, xmag " << fmt(c.xmag) << ", ymag " << fmt(c.ymag);
    if (c.aspect) os << ", aspect " << fmt(*c.aspect);
    os << ", at " << fmt(Vec3(c.camera_to_world[3])) << "\n";
  }

  switch (s.environment.type) {
    case Environment::Type::None: os << "environment: none\n"; break;
    case Environment::Type::Uniform: os << "environment: uniform radiance " << fmt(s.environment.radiance) << "\n"; break;
    case Environment::Type::Map:
      os << "environment: map " << s.environment.map_path << ", scale " << fmt(s.environment.scale) << ", rotation "
         << fmt(s.environment.rotation_deg) << " deg\n";
      break;
  }

  const Bounds b = s.world_bounds();
  if (b.empty()) os << "bounds: empty\n";
  else os << "bounds: " << fmt(b.lo) << " to " << fmt(b.hi) << ", extent " << fmt(b.extent()) << "\n";

  for (const std::string& w : s.warnings) os << "warning: " << w << "\n";
  return os.str();
}

}  // namespace odraz::scene
