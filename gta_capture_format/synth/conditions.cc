#include "gta_capture_format/synth/conditions.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

namespace vo::synth {
namespace {

GtaClipTags Tags(const std::string& weather, const std::string& time_of_day, const std::string& road,
                 const std::string& terrain, const std::string& lens, const std::string& lighting) {
  GtaClipTags t;
  t.weather = weather;
  t.time_of_day = time_of_day;
  t.road = road;
  t.terrain = terrain;
  t.lens = lens;
  t.lighting = lighting;
  t.location = road == "off_road" ? "vo-bench synth countryside" : "vo-bench synth city grid";
  return t;
}

std::vector<Condition> MakeConditions() {
  std::vector<Condition> all;
  Condition day;
  day.name = "day";
  day.game_weather = "EXTRASUNNY";
  day.clock = "12:00:00";
  day.tags = Tags("clear", "day", "on_road", "urban", "clean", "normal");
  all.push_back(day);

  Condition night = day;
  night.name = "night";
  night.game_weather = "CLEAR";
  night.clock = "23:00:00";
  night.tags = Tags("clear", "night", "on_road", "urban", "clean", "normal");
  night.sun_color = Eigen::Vector3d::Zero();
  night.sky_light = {0.004, 0.005, 0.008};
  night.sky_zenith = {0.002, 0.003, 0.008};
  night.sky_horizon = {0.012, 0.012, 0.02};
  night.clouds = 0.2;
  night.night = true;
  night.exposure = 1.2;
  night.noise_sigma = 0.05;
  night.shutter_s = 0.04;  // long exposure: motion blur
  all.push_back(night);

  Condition rain = day;
  rain.name = "rain";
  rain.game_weather = "RAIN";
  rain.clock = "14:00:00";
  rain.tags = Tags("rain", "day", "on_road", "urban", "clean", "normal");
  rain.sun_color = {0.12, 0.12, 0.13};
  rain.sky_light = {0.42, 0.44, 0.47};
  rain.sky_zenith = {0.38, 0.40, 0.43};
  rain.sky_horizon = {0.50, 0.52, 0.55};
  rain.clouds = 1.0;
  rain.fog_distance_m = 70;
  rain.fog_color = {0.45, 0.47, 0.50};
  rain.wet_road = true;
  rain.rain_streaks = 600;
  rain.blur_sigma_px = 1.3;
  rain.noise_sigma = 0.01;
  all.push_back(rain);

  Condition fog = day;
  fog.name = "fog";
  fog.game_weather = "FOGGY";
  fog.clock = "10:00:00";
  fog.tags = Tags("fog", "day", "on_road", "urban", "clean", "normal");
  fog.sun_color = {0.25, 0.25, 0.24};
  fog.sky_light = {0.50, 0.51, 0.53};
  fog.clouds = 1.0;
  fog.fog_distance_m = 16;
  fog.blur_sigma_px = 0.6;  // forward scattering
  fog.fog_color = {0.66, 0.68, 0.70};
  fog.noise_sigma = 0.012;
  all.push_back(fog);

  Condition snow = day;
  snow.name = "snow";
  snow.game_weather = "SNOW";
  snow.clock = "13:00:00";
  snow.tags = Tags("snow", "day", "on_road", "urban", "clean", "normal");
  snow.sun_color = {0.2, 0.2, 0.21};
  snow.sky_light = {0.55, 0.57, 0.60};
  snow.sky_zenith = {0.60, 0.62, 0.66};
  snow.sky_horizon = {0.70, 0.72, 0.75};
  snow.clouds = 1.0;
  snow.fog_distance_m = 70;
  snow.fog_color = {0.78, 0.80, 0.83};
  snow.snow_ground = true;
  snow.snow_flakes = 900;
  snow.noise_sigma = 0.008;
  all.push_back(snow);

  Condition low_sun = day;
  low_sun.name = "low_sun";
  low_sun.clock = "07:20:00";
  low_sun.tags = Tags("clear", "day", "on_road", "urban", "clean", "low_sun");
  low_sun.sun_elevation_deg = 5;
  low_sun.sun_azimuth_deg = 8;
  low_sun.sun_color = {1.6, 1.2, 0.8};
  low_sun.sky_light = {0.22, 0.22, 0.26};
  low_sun.sky_horizon = {0.95, 0.75, 0.55};
  low_sun.sun_disc = 60.0;
  low_sun.glare = true;
  low_sun.exposure = 1.25;
  all.push_back(low_sun);

  Condition drops = day;
  drops.name = "lens_raindrops";
  drops.game_weather = "CLEAR";
  drops.tags = Tags("clear", "day", "on_road", "urban", "raindrops", "normal");
  drops.lens = "raindrops";
  all.push_back(drops);

  Condition dirt = day;
  dirt.name = "lens_dirt";
  dirt.tags = Tags("clear", "day", "on_road", "urban", "dirt", "normal");
  dirt.lens = "dirt";
  all.push_back(dirt);

  Condition off_road = day;
  off_road.name = "off_road";
  off_road.clock = "15:00:00";
  off_road.tags = Tags("clear", "day", "off_road", "dirt_track", "clean", "normal");
  off_road.scene = SceneKind::kOffRoad;
  off_road.sun_elevation_deg = 45;
  all.push_back(off_road);
  return all;
}

double SmoothStepLocal(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

double Scale(int width) { return static_cast<double>(width) / 640.0; }

}  // namespace

const std::vector<Condition>& SynthConditions() {
  static const std::vector<Condition> conditions = MakeConditions();
  return conditions;
}

const Condition* FindSynthCondition(const std::string& name) {
  for (const Condition& c : SynthConditions()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

LensLayer MakeLensLayer(const Condition& condition, int width, int height, std::uint64_t seed) {
  LensLayer layer;
  if (condition.lens == "clean") return layer;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double s = Scale(width);
  if (condition.lens == "raindrops") {
    layer.map_x.create(height, width, CV_32F);
    layer.map_y.create(height, width, CV_32F);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        layer.map_x.at<float>(y, x) = static_cast<float>(x);
        layer.map_y.at<float>(y, x) = static_cast<float>(y);
      }
    }
    layer.drop_alpha = cv::Mat::zeros(height, width, CV_32F);
    layer.drop_shade = cv::Mat::ones(height, width, CV_32F);
    layer.drop_glint = cv::Mat::zeros(height, width, CV_32F);
    const int drops = 34;
    for (int k = 0; k < drops; ++k) {
      const double cx = u01(rng) * width, cy = u01(rng) * height;
      const double r = s * (7.0 + 26.0 * std::pow(u01(rng), 1.6));
      const double squash = 0.75 + 0.35 * u01(rng);  // slightly elongated drops
      for (int y = std::max(0, static_cast<int>(cy - r)); y < std::min(height, static_cast<int>(cy + r) + 1); ++y) {
        for (int x = std::max(0, static_cast<int>(cx - r)); x < std::min(width, static_cast<int>(cx + r) + 1); ++x) {
          const double dx = (x + 0.5 - cx) / r, dy = (y + 0.5 - cy) / (r * squash);
          const double q = dx * dx + dy * dy;
          if (q >= 1.0) continue;
          // A drop is a small lens: it shows an inverted, shrunken view of the scene around it.
          const double shrink = -0.9;
          layer.map_x.at<float>(y, x) = static_cast<float>(std::clamp(cx + shrink * dx * r * 1.6, 0.0, width - 1.0));
          layer.map_y.at<float>(y, x) = static_cast<float>(std::clamp(cy + shrink * dy * r * squash * 1.6 - 0.4 * r, 0.0, height - 1.0));
          layer.drop_alpha.at<float>(y, x) = static_cast<float>(std::min(1.0, 5.0 * (1.0 - q)));
          // The rim darkens (light leaves the drop sideways), a glint sits upper left.
          const double rim = SmoothStepLocal(0.6, 0.95, q) * (1.0 - SmoothStepLocal(0.95, 1.0, q));
          const double glint = std::exp(-((dx + 0.35) * (dx + 0.35) + (dy + 0.4) * (dy + 0.4)) / 0.02);
          layer.drop_shade.at<float>(y, x) = static_cast<float>(1.0 - 0.55 * rim);
          layer.drop_glint.at<float>(y, x) = static_cast<float>(0.5 * glint);
        }
      }
    }
  } else {
    layer.dirt_alpha = cv::Mat::zeros(height, width, CV_32F);
    const int blobs = 22;
    for (int k = 0; k < blobs; ++k) {
      const double cx = u01(rng) * width, cy = u01(rng) * height;
      const double r = s * (6.0 + 30.0 * std::pow(u01(rng), 1.5));
      const double opacity = 0.55 + 0.4 * u01(rng);
      cv::ellipse(layer.dirt_alpha, cv::Point(static_cast<int>(cx), static_cast<int>(cy)),
                  cv::Size(static_cast<int>(r), static_cast<int>(r * (0.6 + 0.5 * u01(rng)))), 180.0 * u01(rng), 0, 360,
                  cv::Scalar(opacity), -1, cv::LINE_AA);
    }
    // Fine specks.
    const int specks = static_cast<int>(std::lround(400 * s * s));
    for (int k = 0; k < specks; ++k) {
      cv::circle(layer.dirt_alpha, cv::Point(static_cast<int>(u01(rng) * width), static_cast<int>(u01(rng) * height)),
                 std::max(1, static_cast<int>(s * (1.0 + 2.0 * u01(rng)))), cv::Scalar(0.3 + 0.4 * u01(rng)), -1, cv::LINE_AA);
    }
    cv::GaussianBlur(layer.dirt_alpha, layer.dirt_alpha, cv::Size(0, 0), 3.0 * s);
    cv::min(layer.dirt_alpha, 0.95, layer.dirt_alpha);
    layer.dirt_color = cv::Vec3f(0.07f, 0.11f, 0.15f);  // BGR: brown
  }
  return layer;
}

cv::Mat FinishFrame(const Condition& c, const cv::Mat& linear_bgr, const std::optional<cv::Point2d>& sun_px,
                    const LensLayer& lens, std::uint64_t frame_seed) {
  const int w = linear_bgr.cols, h = linear_bgr.rows;
  const double s = Scale(w);
  std::mt19937_64 rng(frame_seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  cv::Mat img = linear_bgr.clone();
  if (c.rain_streaks > 0) {
    cv::Mat streaks = cv::Mat::zeros(h, w, CV_32F);
    const double slant = 0.18;
    const int streaks_n = std::max(1, static_cast<int>(std::lround(c.rain_streaks * s * s)));  // per 640 px frame area
    for (int k = 0; k < streaks_n; ++k) {
      const double x = u01(rng) * w, y = u01(rng) * h;
      const double len = s * (10.0 + 35.0 * u01(rng));
      const double bright = 0.08 + 0.17 * u01(rng);
      cv::line(streaks, cv::Point(static_cast<int>(x), static_cast<int>(y)),
               cv::Point(static_cast<int>(x + slant * len), static_cast<int>(y + len)), cv::Scalar(bright),
               std::max(1, static_cast<int>(s)), cv::LINE_AA);
    }
    cv::GaussianBlur(streaks, streaks, cv::Size(0, 0), 0.8 * s);
    cv::Mat streaks3;
    cv::merge(std::vector<cv::Mat>{streaks, streaks, streaks}, streaks3);
    img += streaks3;
  }
  if (c.snow_flakes > 0) {
    cv::Mat near = cv::Mat::zeros(h, w, CV_32F), far = cv::Mat::zeros(h, w, CV_32F);
    const int flakes_n = std::max(1, static_cast<int>(std::lround(c.snow_flakes * s * s)));
    for (int k = 0; k < flakes_n; ++k) {
      const bool big = u01(rng) < 0.25;
      const cv::Point p(static_cast<int>(u01(rng) * w), static_cast<int>(u01(rng) * h));
      const int r = std::max(1, static_cast<int>(s * (big ? 2.5 + 3.0 * u01(rng) : 0.8 + 1.2 * u01(rng))));
      cv::circle(big ? near : far, p, r, cv::Scalar(0.9), -1, cv::LINE_AA);
    }
    cv::GaussianBlur(near, near, cv::Size(0, 0), 1.5 * s);
    cv::Mat flakes = near + far, flakes3;
    cv::min(flakes, 1.0, flakes);
    cv::merge(std::vector<cv::Mat>{flakes, flakes, flakes}, flakes3);
    // Flakes occlude: blend towards white.
    cv::Mat white(h, w, CV_32FC3, cv::Scalar(0.95, 0.95, 0.95));
    img = img.mul(cv::Scalar(1, 1, 1) - flakes3) + white.mul(flakes3);
  }
  if (c.glare) {
    // Bloom of everything brighter than white, a veil proportional to the
    // light in view, and ghosts on the line from the sun through the centre.
    cv::Mat bright;
    cv::max(img - cv::Scalar(1.0, 1.0, 1.0), 0.0, bright);
    cv::Mat small, bloom_wide, bloom_near;
    cv::resize(bright, small, cv::Size(w / 4, h / 4), 0, 0, cv::INTER_AREA);
    cv::GaussianBlur(small, bloom_wide, cv::Size(0, 0), 6.0 * s);  // on the quarter-size image
    cv::resize(bloom_wide, bloom_wide, img.size(), 0, 0, cv::INTER_LINEAR);
    cv::GaussianBlur(bright, bloom_near, cv::Size(0, 0), 3.0 * s);
    const cv::Scalar energy = cv::mean(bright);
    img += 0.5 * bloom_wide + 0.35 * bloom_near;
    img += cv::Scalar(0.55, 0.75, 1.0) * std::min(0.35, 4.0 * energy[1]);
    // Ghosts only while the sun itself is in view (scaled by how much of it is).
    const double visible = std::min(1.0, energy[1] / 0.03);
    if (sun_px && visible > 0.05 && sun_px->x > -0.1 * w && sun_px->x < 1.1 * w && sun_px->y > -0.1 * h && sun_px->y < 1.1 * h) {
      const cv::Point2d centre(w / 2.0, h / 2.0);
      const double ghosts[4] = {0.4, 0.75, 1.3, 1.8};
      cv::Mat flare = cv::Mat::zeros(h, w, CV_32FC3);
      for (int k = 0; k < 4; ++k) {
        const cv::Point2d g = *sun_px + (centre - *sun_px) * ghosts[k];
        cv::circle(flare, cv::Point(static_cast<int>(g.x), static_cast<int>(g.y)), static_cast<int>(s * (10.0 + 14.0 * k)),
                   cv::Scalar(0.10 + 0.05 * k, 0.18, 0.22 - 0.04 * k) * visible, -1, cv::LINE_AA);
      }
      cv::GaussianBlur(flare, flare, cv::Size(0, 0), 2.0 * s);
      img += flare;
    }
  }
  if (c.blur_sigma_px > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), c.blur_sigma_px * s);
  // Exposure and display gamma.
  img *= c.exposure;
  cv::max(img, 0.0, img);
  cv::pow(img, 1.0 / 2.2, img);
  if (!lens.drop_alpha.empty()) {
    cv::Mat blurred, refracted;
    cv::GaussianBlur(img, blurred, cv::Size(0, 0), 2.5 * s);
    cv::remap(blurred, refracted, lens.map_x, lens.map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::Mat a3;
    cv::merge(std::vector<cv::Mat>{lens.drop_alpha, lens.drop_alpha, lens.drop_alpha}, a3);
    img = img.mul(cv::Scalar(1, 1, 1) - a3) + (refracted * 1.08).mul(a3);
    cv::Mat shade3, glint3;
    cv::merge(std::vector<cv::Mat>{lens.drop_shade, lens.drop_shade, lens.drop_shade}, shade3);
    cv::merge(std::vector<cv::Mat>{lens.drop_glint, lens.drop_glint, lens.drop_glint}, glint3);
    img = img.mul(shade3) + glint3;
  }
  if (!lens.dirt_alpha.empty()) {
    cv::Mat a3;
    cv::merge(std::vector<cv::Mat>{lens.dirt_alpha, lens.dirt_alpha, lens.dirt_alpha}, a3);
    cv::Mat dirt(h, w, CV_32FC3, cv::Scalar(lens.dirt_color[0], lens.dirt_color[1], lens.dirt_color[2]));
    img = img.mul(cv::Scalar(1, 1, 1) - a3) + dirt.mul(a3);
  }
  if (c.noise_sigma > 0) {
    // Unit-variance, near-Gaussian (Irwin-Hall of four 16-bit uniforms): one engine draw per sample.
    auto gauss = [](std::mt19937_64& g) {
      const std::uint64_t r = g();
      const double sum = static_cast<double>((r & 0xffff) + ((r >> 16) & 0xffff) + ((r >> 32) & 0xffff) + (r >> 48));
      return (sum / 65535.0 - 2.0) * 1.7320508075688772;
    };
    for (int y = 0; y < h; ++y) {
      auto* row = img.ptr<cv::Vec3f>(y);
      for (int x = 0; x < w; ++x) {
        // Shot-like noise: stronger in the darks after the gain, plus a read floor.
        const double n = c.noise_sigma * gauss(rng);
        const double chroma = 0.4 * c.noise_sigma * gauss(rng);  // blue-red opponent
        row[x][0] += static_cast<float>(n + chroma);
        row[x][1] += static_cast<float>(n);
        row[x][2] += static_cast<float>(n - chroma);
      }
    }
  }
  cv::Mat out;
  img.convertTo(out, CV_8UC3, 255.0);
  return out;
}

}  // namespace vo::synth
