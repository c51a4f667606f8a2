#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/cli/cli_runner.h"

namespace vo::testing {

// An up-to-scale Python backend (python/vo_bench_backend.py) named `name`
// that takes `delay_s` per frame and answers the same step for every frame:
// deterministic numbers (scored with per-frame GT scale), slow enough to be
// stopped mid-run. Writes DIR/NAME.py and the manifest DIR/NAME.json.
inline void WriteSlowPythonMethod(const std::filesystem::path& dir, double delay_s, const std::string& name = "slow") {
  std::ofstream(dir / (name + ".py")) << "import sys, time\nsys.path.insert(0, " << Quoted(VO_BENCH_PYTHON_DIR)
                                      << ")\nimport vo_bench_backend as vb\n"
                                         "class Slow(vb.Backend):\n"
                                         "    name = '" << name << "'\n"
                                         "    translation = 'up-to-scale'\n"
                                         "    def begin(self, info):\n        self.first = True\n"
                                         "    def step(self, image_path, t_ns):\n"
                                         "        time.sleep(" << delay_s << ")\n"
                                         "        if self.first:\n            self.first = False\n            return None\n"
                                         "        return [[1,0,0,0],[0,1,0,0],[0,0,1,0.9]]\n"
                                         "if __name__ == '__main__':\n    vb.run(Slow)\n";
  std::ofstream(dir / (name + ".json")) << R"({"name": ")" << name << R"(", "kind": "process", "command": ["python3", ")"
                                        << name << R"(.py"], "translation": "up-to-scale", "intrinsics": "none"})";
}

}  // namespace vo::testing
