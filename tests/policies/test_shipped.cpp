// The shipped models (models/<network>/) are what their recipes produce:
// the weights say which recipe and iteration made them, the copy of the
// recipe beside them is the recipe in configs/train/, the training log
// covers every iteration of it, and the plugins find them by default.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "mnav/core/simulation.hpp"
#include "mnav/policies/policies.hpp"
#include "train_config.hpp"
#include "weights.hpp"

using namespace mnav;
using namespace mnav::policies;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A model directory under models/, the network it holds, and whether the
// plugin runs it by default (models/<network>/) or only when named
// (weights=models/<dir>/model.pt: the paper-preset deepmnavigate).
struct Model {
  std::string dir, network;
  bool is_default;
};

class Shipped : public ::testing::TestWithParam<Model> {};

}  // namespace

TEST_P(Shipped, ModelMatchesItsRecipe) {
  const std::string net = GetParam().network, name = GetParam().dir;
  const fs::path src = MNAV_SOURCE_DIR, dir = src / "models" / name;
  const fs::path recipe = src / "configs" / "train" / (name + ".yaml");
  ASSERT_TRUE(fs::is_regular_file(dir / "model.pt")) << dir;
  const LoadedWeights w = load_weights((dir / "model.pt").string(), net);
  EXPECT_EQ(w.meta.net.network, net);
  // Provenance: the recipe by its repository path, run to its end.
  EXPECT_EQ(w.meta.provenance.at("config").get<std::string>(), "configs/train/" + name + ".yaml");
  const TrainConfig cfg = load_train_config(recipe.string());
  EXPECT_EQ(w.meta.provenance.at("iteration").get<int>(), cfg.total_iterations());
  EXPECT_EQ(slurp(dir / "config.yaml"), slurp(recipe)) << "models/" << name << "/config.yaml is not the recipe";
  // The observation the weights expect is the recipe's.
  EXPECT_EQ(w.meta.obs.laser.beams, cfg.obs.laser.beams);
  EXPECT_EQ(w.meta.obs.laser.frames, cfg.obs.laser.frames);
  EXPECT_EQ(w.meta.obs.use_map, cfg.obs.use_map);
  EXPECT_EQ(w.meta.obs.guide, cfg.obs.guide);
  if (cfg.obs.guide) {
    EXPECT_EQ(w.meta.obs.guide_clearance, cfg.obs.guide_clearance);
  }
  if (cfg.obs.use_map) {
    EXPECT_EQ(w.meta.obs.map.cells, cfg.obs.map.cells);
    EXPECT_EQ(w.meta.obs.map.extent, cfg.obs.map.extent);
    EXPECT_EQ(w.meta.obs.map_encoder, cfg.obs.map_encoder);
  }
  // One log row per iteration, in order.
  std::ifstream log(dir / "log.csv");
  std::string line;
  std::getline(log, line);
  int rows = 0;
  while (std::getline(log, line))
    if (!line.empty()) {
      EXPECT_EQ(std::stoi(line.substr(0, line.find(','))), rows++);
    }
  EXPECT_EQ(rows, cfg.total_iterations());
  EXPECT_TRUE(fs::is_regular_file(dir / "reward.png"));
  // The plugin finds a default model without being told where it is.
  if (GetParam().is_default) {
    EXPECT_EQ(fs::canonical(default_weights(net)), fs::canonical(dir / "model.pt"));
  } else {
    EXPECT_NE(fs::canonical(default_weights(net)), fs::canonical(dir / "model.pt"));
  }
}

INSTANTIATE_TEST_SUITE_P(Models, Shipped,
                         ::testing::Values(Model{"local-drl", "local-drl", true},
                                           Model{"deepmnavigate", "deepmnavigate", true},
                                           Model{"deepmnavigate-paper", "deepmnavigate", false},
                                           Model{"local-drl-alone", "local-drl", false},
                                           Model{"deepmnavigate-alone", "deepmnavigate", false}),
                         [](const ::testing::TestParamInfo<Model>& i) {
                           std::string n = i.param.dir;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });
