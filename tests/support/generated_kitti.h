#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/support/fixtures.h"

namespace vo::testing {

// A KITTI odometry layout (sequences/NN/{image_0, calib.txt, times.txt},
// poses/NN.txt) with generated drives and tiny uniform images, for runner
// tests that need a dataset but not real pixels. Header-only: the users link
// OpenCV and vo_metrics already.
inline std::filesystem::path MakeGeneratedKittiDataset(const std::string& name, const std::vector<std::size_t>& frames,
                                                      std::uint32_t first_seed = 1) {
  namespace fs = std::filesystem;
  const fs::path root = MakeTempDir(name);
  fs::create_directories(root / "poses");
  for (std::size_t s = 0; s < frames.size(); ++s) {
    const std::string id = (s < 10 ? "0" : "") + std::to_string(s);
    const fs::path dir = root / "sequences" / id;
    fs::create_directories(dir / "image_0");
    std::ofstream(dir / "calib.txt") << "P0: 100 0 32 0 0 100 16 0 0 0 1 0\nP1: 100 0 32 -50 0 100 16 0 0 0 1 0\n"
                                        "P2: 100 0 32 0 0 100 16 0 0 0 1 0\nP3: 100 0 32 0 0 100 16 0 0 0 1 0\n"
                                        "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n";
    std::ofstream times(dir / "times.txt");
    const cv::Mat image(32, 64, CV_8UC1, cv::Scalar(100));
    for (std::size_t i = 0; i < frames[s]; ++i) {
      char file[32];
      std::snprintf(file, sizeof file, "%06zu.png", i);
      cv::imwrite((dir / "image_0" / file).string(), image);
      times << static_cast<double>(i) * 0.1 << "\n";
    }
    WriteTrajectory(root / "poses" / (id + ".txt"), RandomDrive(frames[s], first_seed + static_cast<std::uint32_t>(s)),
                    TrajectoryFormat::kKitti);
  }
  return root;
}

}  // namespace vo::testing
