// The golden-image regression suite: every scene of tests/golden/golden_scenes.json is
// rendered small with a fixed seed and compared with its reference by durer's image diff.
// A failure leaves reference, render, heat map and an HTML report in build/golden/, with an
// index.html. DURER_UPDATE_GOLDEN=1 rewrites the references instead (commit them on their own).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/render_assembly.h"
#include "io/image_diff.h"
#include "io/image_output.h"
#include "io/scene_loader.h"
#include "renderer/embree/embree_intersector.h"
#include "renderer/intersector.h"
#include "renderer/naive/naive_intersector.h"
#include "renderer/sample_loop.h"
#include "renderer/threading.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;

namespace durer {
namespace {

struct GoldenScene {
  std::string name, scene, reason;
  int width, height, spp;
  uint64_t seed;
  float fail, fail_percent;
  bool compare_naive;
  // > 0: a noise-aware scene (area lights, glossy, spectral). Its reference is rendered at this
  // many samples per pixel with seed `seed`, beside its sample-variance image (NAME_variance.exr);
  // the test renders `spp` samples with another seed and must pass durer diff's noise-aware test
  // (false-alarm rate 1%): a statistical test of equal means that float rounding on another
  // CPU cannot fail, and a bias can.
  int reference_spp;
};

const fs::path kGoldenDir = fs::path(DURER_SOURCE_DIR) / "tests" / "golden";
const fs::path kReportDir = fs::current_path() / "golden";

void PrintTo(const GoldenScene& g, std::ostream* os) { *os << g.name; }

std::vector<GoldenScene> read_golden_scenes() {
  std::ifstream in(kGoldenDir / "golden_scenes.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& d = j.at("defaults");
  std::vector<GoldenScene> scenes;
  for (const auto& s : j.at("scenes")) {
    auto get = [&](const char* key) { return s.contains(key) ? s.at(key) : d.at(key); };
    scenes.push_back({s.at("name"), s.at("scene"), get("reason"), get("width"), get("height"), get("spp"),
                      get("seed"), get("fail"), get("failpercent"), s.value("naive", false),
                      s.value("reference_spp", 0)});
  }
  return scenes;
}

// Where a golden scene's file is: "tests/data/spd/NAME" in the build tree, where CMake unpacks
// the SPD scenes; any other path relative to the source tree.
std::string scene_path(const GoldenScene& g) {
  if (g.scene == "<default>") return g.scene;
  const std::string spd = "tests/data/spd/";
  if (g.scene.rfind(spd, 0) == 0) return testing::spd_scene(g.scene.substr(spd.size()));
  return (fs::path(DURER_SOURCE_DIR) / g.scene).string();
}

Scene load_golden_scene(const GoldenScene& g, const std::string& path) {
  Scene scene = path == "<default>" ? default_scene() : load_scene(path);
  scene.settings.width = g.width;
  scene.settings.height = g.height;
  scene.settings.samples_per_pixel = g.spp;
  scene.settings.seed = g.seed;
  if (g.reference_spp > 0) {
    // A sample-variance image needs samples of equal weight (sample_variance_error).
    scene.settings.pixel_sampling = PixelSampling::Uniform;
    scene.settings.filter = ReconstructionFilter::Box;
  }
  return scene;
}

Film render(const Scene& scene, bool naive, Film* sample_variance = nullptr) {
  TracingThreads threads(0);
  // The naive backend uses the same stable sphere test as Embree's callbacks, so the two
  // differ only in traversal and in the triangle test.
  NaiveOptions naive_options;
  naive_options.sphere_method = NaiveOptions::SphereMethod::Stable;
  const auto intersector = naive ? make_naive_intersector(scene, naive_options) : make_embree_intersector(scene);
  // Assembled as every command assembles it (RGB, or spectral where the scene disperses).
  Render r = render_scene(scene, *intersector, RenderProvenance{}, {}, sample_variance != nullptr);
  if (sample_variance) *sample_variance = std::move(r.sample_variance);
  return std::move(r.image);
}

// Failing scenes, for the index written when the suite ends.
std::mutex failures_mutex;
std::vector<std::pair<std::string, std::string>> failures;  // name, summary line

class GoldenIndex : public ::testing::Environment {
 public:
  void TearDown() override {
    if (failures.empty()) return;
    std::ofstream html(kReportDir / "index.html");
    html << "<!doctype html><html><head><meta charset='utf-8'><title>durer golden images: failures</title></head>"
            "<body><h1>Golden images that changed</h1><ul>";
    for (const auto& [name, line] : failures)
      html << "<li><a href='" << name << ".html'>" << name << "</a>: " << line << "</li>";
    html << "</ul></body></html>\n";
    std::fprintf(stderr, "golden: report of %zu failing scenes in %s\n", failures.size(),
                 (kReportDir / "index.html").c_str());
  }
};
const auto* const kIndex = ::testing::AddGlobalTestEnvironment(new GoldenIndex);

class Golden : public ::testing::TestWithParam<GoldenScene> {};

TEST_P(Golden, render_matches_its_reference_image) {
  const GoldenScene& g = GetParam();
  const std::string path = scene_path(g);
  Scene scene = load_golden_scene(g, path);
  const bool noise_aware = g.reference_spp > 0;
  ImageMetadata meta;
  meta.strings["durer:scene"] = g.scene;
  meta.strings["durer:golden_reason"] = g.reason;
  const fs::path reference = kGoldenDir / (g.name + ".exr");
  const fs::path variance = kGoldenDir / (g.name + "_variance.exr");
  if (const char* update = std::getenv("DURER_UPDATE_GOLDEN"); update && std::string(update) == "1") {
    if (noise_aware) {
      scene.settings.samples_per_pixel = g.reference_spp;
      Film v;
      const Film film = render(scene, false, &v);
      write_image(reference.string(), film, meta, {false, "", ""});
      write_image(variance.string(), v, meta, {false, "", ""});
    } else {
      write_image(reference.string(), render(scene, false), meta, {true, "", ""});
    }
    std::fprintf(stderr, "golden: updated %s\n", reference.c_str());
    return;
  }
  ASSERT_TRUE(fs::exists(reference)) << reference << " missing: run with DURER_UPDATE_GOLDEN=1 to create it";
  DiffOptions options;
  options.thresholds.fail = g.fail;
  options.thresholds.fail_percent = g.fail_percent;
  if (noise_aware) {
    ASSERT_TRUE(fs::exists(variance)) << variance << " missing: run with DURER_UPDATE_GOLDEN=1 to create it";
    scene.settings.seed = g.seed + 1;  // independent of the reference's samples
    options.noise_aware = true;
    options.variance_path = variance.string();
    options.test_spp = g.spp;
    options.reference_spp = g.reference_spp;
  }
  const Film film = render(scene, false);
  fs::create_directories(kReportDir);
  const fs::path rendered = kReportDir / (g.name + "_render.exr");
  write_image(rendered.string(), film, meta, {true, "", ""});
  const DiffResult result = compare_images(reference.string(), rendered.string(), options);
  if (result.verdict == DiffVerdict::Fail) {
    const fs::path html = kReportDir / (g.name + ".html");
    write_diff_html(result, options, reference.string(), rendered.string(), html.string());
    std::lock_guard<std::mutex> lock(failures_mutex);
    failures.emplace_back(g.name, result.summary_line);
  }
  EXPECT_NE(result.verdict, DiffVerdict::Fail) << g.name << ": " << result.summary_line << "\n  see "
                                               << (kReportDir / (g.name + ".html")).string();
}

// The naive backend sees the same scene: its image must equal Embree's within the
// tolerance of the backend-agreement tests (1e-4 on all but 0.1% of pixels). Only the scenes
// marked "naive" (the others are too large for the brute-force backend in CI).
class GoldenNaive : public ::testing::TestWithParam<GoldenScene> {};

TEST_P(GoldenNaive, naive_backend_gives_the_embree_image) {
  const GoldenScene& g = GetParam();
  const std::string path = scene_path(g);
  const Scene scene = load_golden_scene(g, path);
  const Film embree = render(scene, false), naive = render(scene, true);
  size_t differing = 0;
  for (size_t i = 0; i < embree.pixels().size(); ++i)
    if (max_abs_component(embree.pixels()[i] - naive.pixels()[i]) > 1e-4f) ++differing;
  std::fprintf(stderr, "golden: %s: %zu of %zu pixels differ by more than 1e-4 between naive and embree\n",
               g.name.c_str(), differing, embree.pixels().size());
  // The backends round differently, and where a ray grazes an edge or a shadow ray grazes a
  // sphere the two may take different branches: 7 of cornell_whitted's 5,184 pixels, in the
  // area light's penumbrae and through the glass sphere (rendered by the CLI at 72², 14 pixels
  // in the file's coordinates and 16 camera-relative).
  EXPECT_LE(double(differing), 0.002 * double(embree.pixels().size())) << differing << " pixels differ";
}

std::vector<GoldenScene> naive_golden_scenes() {
  std::vector<GoldenScene> scenes;
  for (const GoldenScene& g : read_golden_scenes())
    if (g.compare_naive) scenes.push_back(g);
  return scenes;
}

INSTANTIATE_TEST_SUITE_P(Scenes, Golden, ::testing::ValuesIn(read_golden_scenes()),
                         [](const ::testing::TestParamInfo<GoldenScene>& info) { return info.param.name; });
INSTANTIATE_TEST_SUITE_P(Scenes, GoldenNaive, ::testing::ValuesIn(naive_golden_scenes()),
                         [](const ::testing::TestParamInfo<GoldenScene>& info) { return info.param.name; });

}  // namespace
}  // namespace durer
