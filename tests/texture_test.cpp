// Textures (io/oiio_texture.h) and textured materials (renderer/material.h): orientation,
// wrap modes, sRGB decoding, and the per-hit glTF metallic-roughness mapping.
#include "io/oiio_texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "renderer/material.h"

namespace {

using durer::Rgb;
using durer::TextureSampling;

// A 2x2 binary PPM: rows top to bottom, RGB bytes.
std::string ppm(const unsigned char (&rgb)[4][3]) {
  std::string s = "P6\n2 2\n255\n";
  for (const auto& p : rgb) s.append(reinterpret_cast<const char*>(p), 3);
  return s;
}

const unsigned char kTexels[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {128, 128, 128}};

std::shared_ptr<const durer::Texture> texture(const std::string& key, bool srgb, TextureSampling sampling) {
  const std::string bytes = ppm(kTexels);
  return durer::texture_from_encoded_image(key, "texels.ppm", reinterpret_cast<const unsigned char*>(bytes.data()),
                                           bytes.size(), srgb, sampling);
}

// The sRGB transfer function, encoded value to linear (IEC 61966-2-1).
double srgb_to_linear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

TEST(Texture, TexelCentresReadBackTheImageWithTZeroAtTheTopRow) {
  TextureSampling nearest;
  nearest.nearest = true;
  const auto t = texture("orientation", false, nearest);
  EXPECT_EQ(t->lookup(0.25f, 0.25f).rgb, Rgb(1, 0, 0));  // first pixel of the file: top left
  EXPECT_EQ(t->lookup(0.75f, 0.25f).rgb, Rgb(0, 1, 0));
  EXPECT_EQ(t->lookup(0.25f, 0.75f).rgb, Rgb(0, 0, 1));
  EXPECT_NEAR(t->lookup(0.75f, 0.75f).rgb.x, 128.0 / 255.0, 1e-6);
  EXPECT_EQ(t->lookup(0.25f, 0.25f).alpha, 1.0f);  // no alpha channel: opaque
}

TEST(Texture, ColourTexturesAreDecodedFromSrgbBeforeFiltering) {
  TextureSampling nearest;
  nearest.nearest = true;
  const auto t = texture("srgb", true, nearest);
  EXPECT_NEAR(t->lookup(0.75f, 0.75f).rgb.x, srgb_to_linear(128.0 / 255.0), 1e-5);  // 0.2158
  EXPECT_NEAR(t->lookup(0.25f, 0.25f).rgb.x, 1.0, 1e-6);
  // Bilinear halfway between the red and green texel centres: the mean of the linear
  // values (0.5 each), not the decoded mean of the encoded ones.
  const auto bilinear = texture("srgb", true, TextureSampling{});
  const Rgb mid = bilinear->lookup(0.5f, 0.25f).rgb;
  EXPECT_NEAR(mid.x, 0.5, 1e-5);
  EXPECT_NEAR(mid.y, 0.5, 1e-5);
}

TEST(Texture, WrapModesRepeatClampAndMirror) {
  TextureSampling s;
  s.nearest = true;
  const auto repeat = texture("wrap", false, s);
  EXPECT_EQ(repeat->lookup(1.25f, 0.25f).rgb, Rgb(1, 0, 0));
  EXPECT_EQ(repeat->lookup(-0.25f, 0.25f).rgb, Rgb(0, 1, 0));
  s.wrap_s = TextureSampling::Wrap::Clamp;
  const auto clamp = texture("wrap", false, s);
  EXPECT_EQ(clamp->lookup(1.25f, 0.25f).rgb, Rgb(0, 1, 0));
  EXPECT_EQ(clamp->lookup(-3.0f, 0.25f).rgb, Rgb(1, 0, 0));
  s.wrap_s = TextureSampling::Wrap::Mirror;
  const auto mirror = texture("wrap", false, s);
  EXPECT_EQ(mirror->lookup(1.25f, 0.25f).rgb, Rgb(0, 1, 0));
}

TEST(Texture, AnUndecodableImageIsAClearError) {
  const std::string junk = "not an image at all";
  EXPECT_THROW(durer::texture_from_encoded_image("junk", "junk.png", reinterpret_cast<const unsigned char*>(junk.data()),
                                                 junk.size(), true, TextureSampling{}),
               std::runtime_error);
}

// The documented glTF mapping: metal is a mirror or glossy lobe tinted by the base colour,
// roughness r gives the Phong exponent 2/r^4 − 2 (Walter et al. 2007 with alpha = r^2), and
// transmission takes the dielectric base, tinted by the base colour.
TEST(PbrMapping, MetallicRoughnessAndTransmissionMapOntoPhongAndWhitted) {
  durer::Material m;
  durer::pbr_to_phong({Rgb(1.0f, 0.8f, 0.2f), 1.0f, 0.5f, 0.0f}, m);
  EXPECT_EQ(m.kd, 0.0f);
  EXPECT_EQ(m.ks, 1.0f);
  EXPECT_EQ(m.specular_color, Rgb(1.0f, 0.8f, 0.2f));
  EXPECT_NEAR(m.shininess, 30.0f, 1e-4);
  EXPECT_NEAR(m.glossy_exponent, 30.0f, 1e-4);
  durer::pbr_to_phong({Rgb(1.0f), 1.0f, 0.0f, 0.0f}, m);
  EXPECT_EQ(m.glossy_exponent, 0.0f);  // roughness 0: a mirror, one ray
  durer::pbr_to_phong({Rgb(0.5f, 0.7f, 0.9f), 0.0f, 0.25f, 1.0f}, m);
  EXPECT_EQ(m.kd, 0.0f);
  EXPECT_EQ(m.transmittance, 1.0f);
  EXPECT_EQ(m.transmission_color, Rgb(0.5f, 0.7f, 0.9f));
  EXPECT_NEAR(m.transmission_glossy_exponent, 2.0f / std::pow(0.0625f, 2.0f) - 2.0f, 1e-2);
}

TEST(PbrMapping, TexturesModulateTheFactorsPerHit) {
  TextureSampling nearest;
  nearest.nearest = true;
  durer::Material m;
  m.from_pbr = true;
  m.pbr = {Rgb(1.0f), 1.0f, 1.0f, 0.0f};
  m.color_texture = texture("modulate", false, nearest);
  m.metallic_roughness_texture = texture("modulate", false, nearest);  // G roughness, B metallic
  durer::pbr_to_phong(m.pbr, m);
  // Top left texel (1, 0, 0): red base; roughness x 0 and metallic x 0: a diffuse red.
  const durer::Material red = m.at(0.25f, 0.25f);
  EXPECT_EQ(red.color, Rgb(1, 0, 0));
  EXPECT_EQ(red.kd, 1.0f);
  EXPECT_EQ(red.ks, 0.0f);
  EXPECT_TRUE(red.name.empty());
  EXPECT_FALSE(red.textured());
  // Bottom left (0, 0, 1): metallic x 1, roughness x 0: a mirror tinted blue.
  const durer::Material blue = m.at(0.25f, 0.75f);
  EXPECT_EQ(blue.ks, 1.0f);
  EXPECT_EQ(blue.specular_color, Rgb(0, 0, 1));
  EXPECT_EQ(blue.glossy_exponent, 0.0f);
}

TEST(PbrMapping, CoverageOfMaskAndBlend) {
  durer::Material m;
  m.alpha = 0.3f;
  EXPECT_EQ(m.coverage(0, 0), 1.0f);  // opaque ignores alpha
  m.alpha_mode = durer::AlphaMode::Mask;
  EXPECT_EQ(m.coverage(0, 0), 0.0f);
  m.alpha_cutoff = 0.25f;
  EXPECT_EQ(m.coverage(0, 0), 1.0f);
  m.alpha_mode = durer::AlphaMode::Blend;
  EXPECT_FLOAT_EQ(m.coverage(0, 0), 0.3f);
}

}  // namespace
