#pragma once

// A minimal, valid nuScenes table set (one scene, one camera, three frames):
// what the nuScenes fuzz targets start from (the tables fuzzer replaces one
// table with the input) and what the bad-input suite edits.

#include <string>
#include <utility>
#include <vector>

namespace vo::testing {

// (file name, content) of the seven tables the loader reads.
inline std::vector<std::pair<std::string, std::string>> MinimalNuScenesTables() {
  const std::string t = "0000000000000000000000000000000";  // 31 characters; a digit makes a token
  return {
      {"sensor.json", R"([{"token":")" + t + R"(1","channel":"CAM_FRONT","modality":"camera"}])"},
      {"calibrated_sensor.json",
       R"([{"token":")" + t + R"(2","sensor_token":")" + t + R"(1","translation":[1.5,0.0,1.6],)"
       R"("rotation":[0.5,-0.5,0.5,-0.5],"camera_intrinsic":[[1266.4,0.0,816.3],[0.0,1266.4,491.5],[0.0,0.0,1.0]]}])"},
      {"log.json", R"([{"token":")" + t + R"(3","logfile":"n015-2018-07-24-11-22-45+0800","vehicle":"n015",)"
                   R"("date_captured":"2018-07-24","location":"singapore-onenorth"}])"},
      {"scene.json", R"([{"token":")" + t + R"(4","log_token":")" + t + R"(3","nbr_samples":1,)"
                     R"("first_sample_token":")" + t + R"(5","last_sample_token":")" + t + R"(5",)"
                     R"("name":"scene-0001","description":"Night, after rain"}])"},
      {"sample.json", R"([{"token":")" + t + R"(5","timestamp":1000000000,"prev":"","next":"","scene_token":")" +
                          t + R"(4"}])"},
      {"sample_data.json",
       R"([{"token":")" + t + R"(6","sample_token":")" + t + R"(5","ego_pose_token":")" + t +
           R"(6","calibrated_sensor_token":")" + t +
           R"(2","timestamp":1000000000,"fileformat":"jpg","is_key_frame":true,"height":900,"width":1600,)"
           R"("filename":"samples/CAM_FRONT/a.jpg","prev":"","next":""},)"
           R"({"token":")" + t + R"(7","sample_token":")" + t + R"(5","ego_pose_token":")" + t +
           R"(7","calibrated_sensor_token":")" + t +
           R"(2","timestamp":1000083333,"fileformat":"jpg","is_key_frame":false,"height":900,"width":1600,)"
           R"("filename":"sweeps/CAM_FRONT/b.jpg","prev":"","next":""},)"
           R"({"token":")" + t + R"(8","sample_token":")" + t + R"(5","ego_pose_token":")" + t +
           R"(8","calibrated_sensor_token":")" + t +
           R"(2","timestamp":1000166666,"fileformat":"jpg","is_key_frame":false,"height":900,"width":1600,)"
           R"("filename":"sweeps/CAM_FRONT/c.jpg","prev":"","next":""}])"},
      {"ego_pose.json", R"([{"token":")" + t + R"(6","timestamp":1000000000,"rotation":[1,0,0,0],"translation":[0,0,0]},)"
                        R"({"token":")" + t + R"(7","timestamp":1000083333,"rotation":[1,0,0,0],"translation":[1,2,0]},)"
                        R"({"token":")" + t + R"(8","timestamp":1000166666,"rotation":[1,0,0,0],"translation":[2,4,0]}])"},
  };
}

}  // namespace vo::testing
