// scene/scene.h: the renderer's scene, independent of any file format.
// scene/gltf_loader.* fills it from glTF 2.0 (the only code that knows
// tinygltf); geometry/ builds the Embree BVH from it; render/ shades it.
// All quantities are in world units (metres, as glTF), radiometric values in
// linear Rec.709 RGB.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "odraz/math.h"
#include "odraz/spectrum.h"

namespace odraz::scene {

using Mat4 = glm::mat4;
using Vec4 = glm::vec4;

// ---- textures ---------------------------------------------------------------
enum class Wrap { Repeat, ClampToEdge, MirroredRepeat };
enum class Filter { Nearest, Linear };
// How a minified lookup blends the levels of the mip pyramid (glTF's minFilter
// *_MIPMAP_NEAREST: the nearest level, *_MIPMAP_LINEAR: trilinear; plain
// NEAREST or LINEAR: none, level 0 only).
enum class MipFilter { None, Nearest, Linear };

// Decoded texels as stored in the file (8- or 16-bit normalised to [0, 1]);
// colour textures are sRGB-decoded at lookup by the material code, which
// knows the texture's role. The loader stores 4 channels (RGBA), or 3 (RGB)
// when the alpha channel is 1 everywhere: a missing alpha channel means 1.
// Grey images are expanded to RGB(A).
struct Image {
  std::string name;
  int width = 0, height = 0, channels = 0;  // channels 1..4
  std::vector<float> texels;                // row-major, top row first, width*height*channels
};

struct TextureRef {
  int image = -1;  // index into Scene::images; -1: no texture
  int texcoord = 0;  // TEXCOORD_n set (after KHR_texture_transform's override)
  Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
  Filter filter = Filter::Linear;  // magnification (glTF magFilter)
  // Minification (glTF minFilter): the filter within a level and between
  // levels. A sampler without minFilter gets trilinear (LINEAR_MIPMAP_LINEAR).
  Filter min_filter = Filter::Linear;
  MipFilter mip_filter = MipFilter::Linear;
  // KHR_texture_transform as a 3x3 matrix applied to (u, v, 1).
  glm::mat3 transform{1.0f};
  float scale = 1.0f;  // normalTexture.scale or occlusionTexture.strength
  bool valid() const { return image >= 0; }
};

// ---- materials --------------------------------------------------------------
// A parameter of the project's material extension (ODRAZ_materials_bsdf):
// numbers (1 or 3 of them) or a string (e.g. a preset name or a data path).
struct LobeParam {
  std::vector<float> numbers;
  std::string text;
};

enum class AlphaMode { Opaque, Mask, Blend };

struct Material {
  std::string name;
  // pbrMetallicRoughness
  Spectrum base_color{1.0f};  // linear
  float alpha = 1.0f;         // baseColorFactor.a (stored; see alpha_mode)
  AlphaMode alpha_mode = AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;  // AlphaMode::Mask
  TextureRef base_color_texture;
  float metallic = 1.0f, roughness = 1.0f;
  TextureRef metallic_roughness_texture;  // B = metallic, G = roughness
  TextureRef normal_texture;     // scale = normalTexture.scale
  TextureRef occlusion_texture;  // scale = occlusionTexture.strength (stored, unused by a path tracer)
  Spectrum emissive{0.0f};  // emissiveFactor x KHR_materials_emissive_strength
  TextureRef emissive_texture;
  bool double_sided = false;
  // KHR_materials_ior
  float ior = 1.5f;
  // KHR_materials_transmission
  float transmission = 0.0f;
  TextureRef transmission_texture;
  // KHR_materials_volume: present => the object is a solid that refracts;
  // absent with transmission => thin-walled.
  // A volume whose thicknessFactor is 0 is thin-walled (glTF spec), so
  // has_volume is only set when the extension is present AND thickness > 0.
  bool has_volume = false;
  float thickness = 0.0f;  // thicknessFactor (object-space units)
  TextureRef thickness_texture;  // G channel
  Spectrum attenuation_color{1.0f};
  float attenuation_distance = 0.0f;  // 0 = infinite (no absorption)
  // KHR_materials_specular (specularTexture: A channel; specularColorTexture: RGB, sRGB)
  float specular = 1.0f;
  Spectrum specular_color{1.0f};
  TextureRef specular_texture, specular_color_texture;
  // KHR_materials_anisotropy
  float anisotropy_strength = 0.0f;
  float anisotropy_rotation = 0.0f;  // radians, counter-clockwise from the tangent
  TextureRef anisotropy_texture;  // RG = direction in tangent space, B = strength
  // KHR_materials_dispersion (Abbe-style coefficient, 0 = none)
  float dispersion = 0.0f;
  // KHR_materials_clearcoat (a GGX coat of IOR 1.5 over the material)
  float clearcoat = 0.0f;            // clearcoatFactor (0 = no coat)
  TextureRef clearcoat_texture;      // R
  float clearcoat_roughness = 0.0f;  // clearcoatRoughnessFactor
  TextureRef clearcoat_roughness_texture;  // G
  TextureRef clearcoat_normal_texture;     // scale = clearcoatNormalTexture.scale
  // KHR_materials_sheen (Charlie sheen over the material; black = none)
  Spectrum sheen_color{0.0f};        // sheenColorFactor (linear)
  TextureRef sheen_color_texture;    // RGB, sRGB
  float sheen_roughness = 0.0f;      // sheenRoughnessFactor
  TextureRef sheen_roughness_texture;  // A
  // KHR_materials_diffuse_transmission (thin Lambertian transmission)
  float diffuse_transmission = 0.0f;            // diffuseTransmissionFactor
  TextureRef diffuse_transmission_texture;      // A
  Spectrum diffuse_transmission_color{1.0f};    // diffuseTransmissionColorFactor (linear)
  TextureRef diffuse_transmission_color_texture;  // RGB, sRGB
  // KHR_materials_iridescence (a thin film on the material's Fresnel; 0 = none).
  // Thickness: mix(minimum, maximum, texture G) nm, maximum without a texture.
  float iridescence = 0.0f;                  // iridescenceFactor
  TextureRef iridescence_texture;            // R (linear)
  float iridescence_ior = 1.3f;              // iridescenceIor
  float iridescence_thickness_min = 100.0f;  // iridescenceThicknessMinimum (nm)
  float iridescence_thickness_max = 400.0f;  // iridescenceThicknessMaximum (nm)
  TextureRef iridescence_thickness_texture;  // G (linear)
  // KHR_materials_unlit: no scattering; the surface shows its base colour
  // (x texture x COLOR_0) as emitted radiance.
  bool unlit = false;
  // ODRAZ_materials_bsdf: when `lobe` is non-empty it replaces the core
  // material (emission and normal map still apply).
  std::string lobe;
  std::map<std::string, LobeParam> lobe_params;
  // Which glTF extensions this material used (for `odraz info`), e.g.
  // "KHR_materials_transmission".
  std::vector<std::string> extensions;

  // The textures glTF stores sRGB-encoded (colour roles: decoded to linear
  // before filtering, render/texture.h); every other texture is linear.
  std::array<const TextureRef*, 5> srgb_textures() const {
    return {&base_color_texture, &emissive_texture, &specular_color_texture, &sheen_color_texture,
            &diffuse_transmission_color_texture};
  }
};

// ---- geometry ---------------------------------------------------------------
// One glTF primitive, triangulated.
struct Primitive {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;      // empty: flat shading from the geometric normal
  std::vector<Vec4> tangents;     // empty: generated when a material needs them
  std::vector<Vec2> texcoords[2]; // TEXCOORD_0, TEXCOORD_1 (empty when absent)
  // COLOR_0 as linear RGBA (a VEC3 accessor gives alpha 1; normalised
  // integers read as c / (2^b - 1)); empty when absent, which means
  // (1, 1, 1, 1). Core glTF multiplies the base colour and alpha by it.
  std::vector<Vec4> colors;
  std::vector<uint32_t> indices;  // 3 per triangle
  int material = -1;              // -1: the default material (white Lambert-like core PBR)
  size_t triangle_count() const { return indices.size() / 3; }
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
};

// A placed mesh: the node's world transform (hierarchy composed).
struct Instance {
  int mesh = -1;
  Mat4 object_to_world{1.0f};
  std::string node_name;
};

// ---- cameras and lights -------------------------------------------------------
struct Camera {
  enum class Type { Perspective, Orthographic } type = Type::Perspective;
  std::string name;
  float yfov = 0.8f;              // radians (perspective)
  std::optional<float> aspect;    // width / height when the file gives it
  float xmag = 1.0f, ymag = 1.0f; // half extents (orthographic)
  float znear = 0.01f;
  Mat4 camera_to_world{1.0f};     // looks down -z, +y up (glTF)
};

struct PunctualLight {
  enum class Type { Point, Spot, Directional } type = Type::Point;
  std::string name;
  Spectrum color{1.0f};
  // Radiometric: point/spot radiant intensity in W/sr, directional
  // irradiance in W/m^2 on a surface facing the light (x color). The glTF
  // loader converts the file's candela/lux (LoadOptions::light_units).
  float intensity = 1.0f;
  float range = 0.0f;  // 0: infinite
  float inner_cone = 0.0f, outer_cone = kPiOver4;
  Vec3 position{0.0f};
  Vec3 direction{0.0f, 0.0f, -1.0f};  // world direction the light points to
};

struct Environment {
  enum class Type { None, Uniform, Map } type = Type::None;
  Spectrum radiance{0.0f};  // Uniform
  std::string map_path;     // Map: equirectangular EXR/HDR, read by image/
  float scale = 1.0f;
  float rotation_deg = 0.0f;  // about +y (up)
};

struct Bounds {
  Vec3 lo{std::numeric_limits<float>::max()}, hi{-std::numeric_limits<float>::max()};
  void extend(Vec3 p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
  void extend(const Bounds& b) { lo = glm::min(lo, b.lo); hi = glm::max(hi, b.hi); }
  bool empty() const { return lo.x > hi.x; }
  Vec3 center() const { return 0.5f * (lo + hi); }
  Vec3 extent() const { return hi - lo; }
};

struct Scene {
  std::string source_path;  // the file it came from
  std::string name;         // the glTF scene's name (may be empty)
  int scene_index = 0;      // which glTF scene was loaded
  std::vector<Image> images;
  std::vector<Material> materials;
  std::vector<Mesh> meshes;
  std::vector<Instance> instances;
  std::vector<Camera> cameras;
  std::vector<PunctualLight> lights;
  Environment environment;
  // KHR_materials_variants: the file's variant names, in order, and the one
  // loaded (-1: none, the primitives' own materials).
  std::vector<std::string> variants;
  int variant = -1;
  // Things that were ignored while loading (animations, skins, morph targets,
  // unknown optional extensions...), one sentence each, for the CLI to print.
  std::vector<std::string> warnings;

  // A hash of what the scene holds after loading (common/hash.h, FNV-1a):
  // every primitive's vertex data and indices and material index, the
  // instances' meshes and transforms, and every image's size and texels, so
  // it changes when a buffer or texture file changes, not only the glTF.
  // Materials, cameras and lights are not in it (they come from the glTF
  // JSON, which callers hash as bytes).
  uint64_t content_hash() const;

  Bounds world_bounds() const;  // of all instanced triangles (vertices they use)
  size_t unique_triangle_count() const;     // over meshes, each counted once
  size_t instanced_triangle_count() const;  // over instances
};

// A perspective camera framing `bounds` (its bounding sphere fits the
// narrower of the two fields of view), looking from +z towards the centre,
// +y up, yfov 0.8 rad. Empty bounds: a camera at (0, 0, 1) looking at the
// origin.
Camera default_camera(const Bounds& bounds, float aspect);

}  // namespace odraz::scene
