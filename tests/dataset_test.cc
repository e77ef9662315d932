// `kinsim render` end to end: the native files read back to the analytic values, the same seed
// gives the same bytes with one and two threads, and bad input leaves nothing behind.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "sim/dataset.h"
#include "tests/test_util.h"

namespace kinsim {
namespace {

namespace fs = std::filesystem;

struct Command {
  int exit_code;
  std::string out, err;
};

Command RunKinsim(const std::string& args, const testing::TempDir& dir) {
  const std::string cmd = std::string(KINSIM_BINARY) + " " + args + " >" + (dir / "stdout").string() + " 2>" +
                          (dir / "stderr").string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ReadFile(dir / "stdout"), ReadFile(dir / "stderr")};
}

std::vector<fs::path> FilesUnder(const fs::path& root) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), root));
  std::sort(files.begin(), files.end());
  return files;
}

TEST(NativeDataset, WallReads2000MillimetresWithGroundTruth) {
  testing::TempDir dir;
  const auto s = sim::LoadScenario(testing::SourceDir() / "scenarios" / "wall.yaml");
  sim::RenderOptions options;
  options.out = dir / "out";
  options.frames = 2;
  const auto summary = sim::RenderDataset(s, options);
  EXPECT_EQ(summary.frames, 2);
  const cv::Mat depth = cv::imread((dir / "out/k0/depth/000001.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  ASSERT_EQ(depth.cols, 640);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) ASSERT_EQ(depth.at<uint16_t>(v, u), 2000);
  const cv::Mat labels = cv::imread((dir / "out/k0/labels/000000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(labels.type(), CV_16UC1);
  EXPECT_EQ(labels.at<uint16_t>(240, 320), 1);
  const cv::Mat rgb = cv::imread((dir / "out/k0/rgb/000000.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(rgb.type(), CV_8UC3);

  const auto gt = nlohmann::json::parse(ReadFile(dir / "out/k0/gt/000001.json"));
  EXPECT_NEAR(gt["time_s"].get<double>(), 1.0 / 30, 1e-12);
  EXPECT_EQ(gt["objects"][0]["visible_pixels"].get<int>(), 640 * 480);
  const auto t = gt["world_from_projector"]["t"];
  EXPECT_NEAR(t[0].get<double>(), 0.075, 1e-12);  // +x of the IR camera = world +x here
  EXPECT_NEAR(gt["world_from_rgb"]["t"][0].get<double>(), -0.025, 1e-12);
  const auto sensors = nlohmann::json::parse(ReadFile(dir / "out/sensors.json"));
  EXPECT_EQ(sensors[0]["depth_intrinsics"]["fx"].get<double>(), 580.0);
  const auto objects = nlohmann::json::parse(ReadFile(dir / "out/objects.json"));
  EXPECT_EQ(objects[0]["class"], "background");
  // No temporary file is left behind.
  for (const auto& f : FilesUnder(dir / "out")) EXPECT_EQ(f.string().find(".tmp."), std::string::npos) << f;
}

// A checkerboard's ground truth lists its inner corners: each is the board's pose applied to
// its corner on the printed board, and lands in the RGB image where the pinhole model (525 px,
// centre 319.5, 239.5) puts it through the frame's world_from_rgb.
TEST(NativeDataset, CheckerboardCornersAreInTheGroundTruth) {
  testing::TempDir dir;
  const auto s = sim::LoadScenario(testing::SourceDir() / "scenarios" / "calib_checkerboard.yaml");
  sim::RenderOptions options;
  options.out = dir / "out";
  options.frames = 1;
  sim::RenderDataset(s, options);
  const auto gt = nlohmann::json::parse(ReadFile(dir / "out/k0/gt/000000.json"));
  const auto pose = [](const nlohmann::json& j) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t.linear()(r, c) = j["R"][3 * r + c].get<double>();
      t.translation()[r] = j["t"][r].get<double>();
    }
    return t;
  };
  const Eigen::Isometry3d world_from_board = pose(gt["objects"][0]["world_from_object"]);
  const Eigen::Isometry3d rgb_from_world = pose(gt["world_from_rgb"]).inverse();
  const auto& corners = gt["objects"][0]["corners"];
  const std::vector<Eigen::Vector3d> printed = s.objects[0].shape.board.InnerCorners();
  ASSERT_EQ(printed.size(), 24u);  // 7 x 5 squares: 6 x 4 inner corners
  ASSERT_EQ(corners["world"].size(), 24u);
  ASSERT_EQ(corners["rgb_px"].size(), 24u);
  EXPECT_NEAR(printed[0].x(), -0.2, 1e-12);  // 2.5 squares of 8 cm left of the centre
  EXPECT_NEAR(printed[0].y(), -0.12, 1e-12);
  for (size_t i = 0; i < printed.size(); ++i) {
    const Eigen::Vector3d w = world_from_board * printed[i];
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(corners["world"][i][k].get<double>(), w[k], 1e-9);
    const Eigen::Vector3d r = rgb_from_world * w;
    EXPECT_NEAR(corners["rgb_px"][i][0].get<double>(), 525 * r.x() / r.z() + 319.5, 1e-6);
    EXPECT_NEAR(corners["rgb_px"][i][1].get<double>(), 525 * r.y() / r.z() + 239.5, 1e-6);
  }
}

TEST(NativeDataset, SameSeedGivesIdenticalBytesWithOneAndTwoThreads) {
  testing::TempDir dir;
  const std::string scenario = (testing::SourceDir() / "scenarios" / "room_ball.yaml").string();
  ASSERT_EQ(RunKinsim("--threads 1 render " + scenario + " --frames 4 --out " + (dir / "a").string(), dir).exit_code, 0);
  ASSERT_EQ(RunKinsim("--threads 2 render " + scenario + " --frames 4 --out " + (dir / "b").string(), dir).exit_code, 0);
  const auto files = FilesUnder(dir / "a");
  ASSERT_EQ(files, FilesUnder(dir / "b"));
  EXPECT_EQ(files.size(), 4u + 4 * 6);  // scenario, sensors, objects, complete.json + 6 per frame
  for (const auto& f : files) EXPECT_EQ(ReadFile(dir / "a" / f), ReadFile(dir / "b" / f)) << f;
  // The ball moves: frames differ.
  EXPECT_NE(ReadFile(dir / "a/k0/depth/000000.png"), ReadFile(dir / "a/k0/depth/000003.png"));
}

TEST(NativeDataset, KilledRenderResumesToTheSameBytes) {
  testing::TempDir dir;
  const std::string scenario = (testing::SourceDir() / "scenarios" / "room_ball.yaml").string();
  const std::string out = (dir / "killed").string();
  // SIGKILL mid-run, once a few frames are on disk (however slow the build): no chance to
  // clean up. The shell reports the render's own exit status (137 = killed).
  const std::string script = "( " + std::string(KINSIM_BINARY) + " render " + scenario + " --frames 40 --out " + out +
                             " >/dev/null 2>&1 & pid=$!; for i in $(seq 6000); do [ -f " + out +
                             "/k0/gt/000003.json ] && break; sleep 0.01; done; kill -9 $pid; wait $pid; exit $? )";
  const int status = std::system(script.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 137) << "the render finished before it was killed";
  EXPECT_FALSE(fs::exists(dir / "killed/complete.json"));  // never mistaken for finished
  EXPECT_EQ(RunKinsim("render " + scenario + " --frames 40 --out " + out, dir).exit_code, 2);  // not empty
  const Command resumed = RunKinsim("render " + scenario + " --frames 40 --out " + out + " --resume", dir);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("resumed at frame"), std::string::npos) << resumed.out;
  ASSERT_EQ(RunKinsim("render " + scenario + " --frames 40 --out " + (dir / "whole").string(), dir).exit_code, 0);
  // Temporary files of the killed run may remain; everything else is identical.
  std::vector<fs::path> killed;
  for (const auto& f : FilesUnder(dir / "killed"))
    if (f.string().find(".tmp.") == std::string::npos) killed.push_back(f);
  ASSERT_EQ(killed, FilesUnder(dir / "whole"));
  for (const auto& f : killed) ASSERT_EQ(ReadFile(dir / "killed" / f), ReadFile(dir / "whole" / f)) << f;
  // The marker lists every file with its checksum.
  const auto marker = nlohmann::json::parse(ReadFile(dir / "whole/complete.json"));
  EXPECT_EQ(marker["frames"].get<int>(), 40);
  EXPECT_EQ(marker["file_count"].get<size_t>(), killed.size() - 1);
  EXPECT_EQ(marker["files"]["k0/depth/000039.png"]["bytes"].get<size_t>(),
            ReadFile(dir / "whole/k0/depth/000039.png").size());
  // Resuming a finished dataset does nothing; resuming with another seed is refused.
  EXPECT_EQ(RunKinsim("render " + scenario + " --frames 40 --out " + out + " --resume", dir).exit_code, 0);
  const Command other = RunKinsim("render " + scenario + " --frames 40 --seed 99 --out " + out + " --resume", dir);
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("holds another dataset"), std::string::npos);
}

TEST(NativeDataset, WritesNothingOutsideOut) {
  // A scenario in its own directory, rendered from there: afterwards the only new paths are
  // under --out (and the test's own stdout/stderr captures).
  testing::TempDir dir;
  fs::copy(testing::SourceDir() / "tests/data/meshes", dir / "meshes", fs::copy_options::recursive);
  testing::WriteText(dir / "t.yaml",
                     testing::OneSensorScenario(testing::WallAt(2.0) +
                                                "  - {name: cube, class: stationary, shape: {mesh: {file: meshes/cube.off}}, "
                                                "pose: {position: [0, 1.5, 1]}}\n"));
  const auto before = FilesUnder(dir.path());
  ASSERT_EQ(RunKinsim("render " + (dir / "t.yaml").string() + " --out " + (dir / "out").string(), dir).exit_code, 0);
  for (const auto& f : FilesUnder(dir.path())) {
    const bool old = std::find(before.begin(), before.end(), f) != before.end();
    const std::string s = f.string();
    EXPECT_TRUE(old || s.rfind("out/", 0) == 0 || s == "stdout" || s == "stderr") << s;
  }
  EXPECT_TRUE(fs::exists(dir / "out/complete.json"));
}

TEST(Cli, BadScenarioExitsTwoWithOneLineAndWritesNothing) {
  testing::TempDir dir;
  testing::WriteText(dir / "bad.yaml", testing::OneSensorScenario(
                                           "  - {name: a, class: background, shape: {box: {size: [1, 0, 1]}}}\n"));
  // The scenario name must match its file: write it as t.yaml.
  fs::rename(dir / "bad.yaml", dir / "t.yaml");
  const Command c = RunKinsim("render " + (dir / "t.yaml").string() + " --out " + (dir / "out").string(), dir);
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_EQ(c.err, "kinsim: error: " + (dir / "t.yaml").string() +
                       ": objects[0].shape.box.size: box sizes must be positive (got [1, 0, 1])\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, BadArgumentsExitTwo) {
  testing::TempDir dir;
  for (const std::string& args : {std::string("render"), std::string("render wall"), std::string("frobnicate"),
                                   std::string("render wall --out x --frames 0"), std::string("render nosuch --out x"),
                                   std::string("--threads -1 list"), std::string("list everything"),
                                   std::string("render wall --out /etc/passwd")}) {
    SCOPED_TRACE(args);
    const Command c = RunKinsim(args, dir);
    EXPECT_EQ(c.exit_code, 2);
    EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 1) << c.err;
    EXPECT_EQ(c.err.rfind("kinsim: error: ", 0), 0u) << c.err;
  }
  EXPECT_FALSE(fs::exists("x"));
}

TEST(Cli, ListsBundledScenarios) {
  testing::TempDir dir;
  const Command c = RunKinsim("list scenarios", dir);
  EXPECT_EQ(c.exit_code, 0);
  for (const char* name : {"wall", "shadow", "room_ball", "room_10k"}) EXPECT_NE(c.out.find(name), std::string::npos);
}

}  // namespace
}  // namespace kinsim
