#include "sim/sensor/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "slam/io/error.h"

namespace loopbench::sim {
namespace {

cv::Mat Flat(int width, int height, float r, float g, float b) {
  return cv::Mat(height, width, CV_32FC3, cv::Scalar(r, g, b));
}

// A ramp over x and a second ramp over y in the other channels, including values outside [0, 1].
cv::Mat Ramp(int width, int height) {
  cv::Mat image(height, width, CV_32FC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<cv::Vec3f>(y, x) = cv::Vec3f(-0.1f + 1.2f * x / (width - 1), 1.0f * y / (height - 1), 0.3f);
    }
  }
  return image;
}

SensorOptions QuietOptions() {
  SensorOptions options;
  options.exposure_jitter_pct = 0;
  options.read_noise_e = 0;
  options.full_well_e = 1e14;  // shot noise ~1e-7 relative: far below one 8-bit step
  options.vignetting = 0;
  options.gamma = 1.0;
  return options;
}

TEST(SensorModel, DisabledIsIdealGammaAndQuantisation) {
  SensorOptions options;
  options.enabled = false;
  options.rgb = true;
  const cv::Mat radiance = Ramp(37, 23);
  const cv::Mat out = SensorModel(options).Apply(radiance, 7, 3, 0);
  ASSERT_EQ(out.type(), CV_8UC3);
  for (int y = 0; y < radiance.rows; ++y) {
    for (int x = 0; x < radiance.cols; ++x) {
      const cv::Vec3f v = radiance.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c) {
        const double linear = v[2 - c];  // BGR out of RGB in
        const double expected = std::round(std::pow(std::clamp(linear, 0.0, 1.0), 1 / 2.2) * 255);
        ASSERT_EQ(out.at<cv::Vec3b>(y, x)[c], expected) << x << "," << y << "," << c;
      }
    }
  }
  options.rgb = false;
  const cv::Mat grey = SensorModel(options).Apply(radiance, 7, 3, 0);
  ASSERT_EQ(grey.type(), CV_8UC1);
  const cv::Vec3f v = radiance.at<cv::Vec3f>(10, 20);
  const double luminance = 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
  EXPECT_EQ(grey.at<std::uint8_t>(10, 20), std::round(std::pow(std::clamp(luminance, 0.0, 1.0), 1 / 2.2) * 255));
}

TEST(SensorModel, SameSeedIsBitIdenticalOtherFrameDiffers) {
  const SensorModel model{SensorOptions{}};
  const cv::Mat radiance = Ramp(64, 48);
  const cv::Mat a = model.Apply(radiance, 42, 5, 0);
  const cv::Mat b = model.Apply(radiance, 42, 5, 0);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  const cv::Mat other_frame = model.Apply(radiance, 42, 6, 0);
  const cv::Mat other_camera = model.Apply(radiance, 42, 5, 1);
  const cv::Mat other_seed = model.Apply(radiance, 43, 5, 0);
  EXPECT_GT(cv::countNonZero(a != other_frame), a.total() / 4);
  EXPECT_GT(cv::countNonZero(a != other_camera), a.total() / 4);
  EXPECT_GT(cv::countNonZero(a != other_seed), a.total() / 4);
  // Independent of the thread count: a single-threaded run gives the same bytes.
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat serial = model.Apply(radiance, 42, 5, 0);
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(a, serial, cv::NORM_INF), 0);
}

TEST(SensorModel, NoiseStdOnFlatFieldMatchesModel) {
  SensorOptions options = QuietOptions();
  options.full_well_e = 4000;
  options.read_noise_e = 6;
  options.rgb = true;  // a flat grey in every channel; read the green one
  const double level = 0.5;
  const cv::Mat out = SensorModel(options).Apply(Flat(200, 200, level, level, level), 1, 0, 0);
  cv::Mat green;
  cv::extractChannel(out, green, 1);
  cv::Scalar mean, stddev;
  cv::meanStdDev(green, mean, stddev);
  const double electrons = level * options.full_well_e;
  const double expected_std = std::sqrt(electrons + 36.0) / options.full_well_e * 255.0;
  EXPECT_NEAR(mean[0], level * 255, 0.3);
  EXPECT_NEAR(stddev[0], std::sqrt(expected_std * expected_std + 1.0 / 12), 0.1 * expected_std);
}

TEST(SensorModel, LeftAndRightShareTheFrameGain) {
  SensorOptions options = QuietOptions();
  options.exposure_jitter_pct = 10;
  const SensorModel model(options);
  const cv::Mat radiance = Flat(16, 16, 0.5f, 0.5f, 0.5f);
  bool gain_changed = false;
  for (int frame = 0; frame < 5; ++frame) {
    const cv::Mat left = model.Apply(radiance, 9, frame, 0);
    const cv::Mat right = model.Apply(radiance, 9, frame, 1);
    EXPECT_EQ(cv::norm(left, right, cv::NORM_INF), 0) << frame;
    const double expected = std::round(std::clamp(0.5 * FrameGain(options, 9, frame), 0.0, 1.0) * 255);
    EXPECT_EQ(left.at<std::uint8_t>(3, 3), expected);
    if (std::abs(FrameGain(options, 9, frame) - 1.0) > 0.02) gain_changed = true;
  }
  EXPECT_TRUE(gain_changed);
  EXPECT_EQ(FrameGain(options, 9, 3), FrameGain(options, 9, 3));
}

TEST(SensorModel, VignettingDarkensCornersBySetAmount) {
  SensorOptions options = QuietOptions();
  options.vignetting = 0.4;
  const int width = 41, height = 31;
  const cv::Mat out = SensorModel(options).Apply(Flat(width, height, 1.0f, 1.0f, 1.0f), 0, 0, 0);
  EXPECT_EQ(out.at<std::uint8_t>(15, 20), 255);  // the centre pixel
  for (const auto& [x, y] : {std::pair{0, 0}, {width - 1, 0}, {0, height - 1}, {width - 1, height - 1}}) {
    EXPECT_EQ(out.at<std::uint8_t>(y, x), std::round(0.6 * 255)) << x << "," << y;
  }
  // Monotone from the centre outwards along the diagonal.
  EXPECT_GT(VignettingFactor(0.4, 10, 7, width, height), VignettingFactor(0.4, 5, 4, width, height));
  EXPECT_DOUBLE_EQ(VignettingFactor(0.4, 0, 0, width, height), 0.6);
}

// Grey radiance (the renderer's one-channel output) gives the image of the colour radiance
// whose luminance it is: the same noise draws, so at most a rounding apart.
TEST(SensorModel, GreyRadianceGivesTheGreyImageOfItsColourRadiance) {
  const cv::Mat colour = Ramp(64, 48);
  cv::Mat grey(colour.size(), CV_32FC1);
  for (int y = 0; y < colour.rows; ++y) {
    for (int x = 0; x < colour.cols; ++x) {
      const cv::Vec3f c = colour.at<cv::Vec3f>(y, x);
      grey.at<float>(y, x) = static_cast<float>(0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]);
    }
  }
  const SensorModel sensor{SensorOptions{}};  // noise, gain jitter and vignetting on
  const cv::Mat from_colour = sensor.Apply(colour, 7, 3, 1);
  const cv::Mat from_grey = sensor.Apply(grey, 7, 3, 1);
  ASSERT_EQ(from_grey.type(), CV_8UC1);
  cv::Mat difference;
  cv::absdiff(from_colour, from_grey, difference);
  double largest = 0;
  cv::minMaxLoc(difference, nullptr, &largest);
  EXPECT_LE(largest, 1);
  EXPECT_LE(cv::countNonZero(difference), static_cast<int>(difference.total() / 100));
  // And the same pixels differ between frames: the comparison above is not of constants.
  EXPECT_GT(cv::countNonZero(from_grey != sensor.Apply(grey, 7, 4, 1)), 0);

  SensorOptions rgb;
  rgb.rgb = true;
  EXPECT_THROW(SensorModel(rgb).Apply(grey, 7, 3, 1), std::exception) << "colour output needs colour radiance";
}

TEST(SensorOptions, CheckRejectsNegativeNoiseNamingField) {
  SensorOptions options;
  options.read_noise_e = -1;
  try {
    options.Check("config.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "sensor.read_noise_e");
    EXPECT_EQ(e.file(), "config.json");
  }
  options = SensorOptions{};
  options.vignetting = 1.5;
  EXPECT_THROW(options.Check(), InputError);
  options = SensorOptions{};
  options.motion_blur_samples = 0;
  EXPECT_THROW(options.Check(), InputError);
}

TEST(SensorOptions, JsonUnknownKeyRejectedAndRoundTrip) {
  try {
    ReadSensorOptions({{"read_noise", 3}}, "config.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "sensor.read_noise");
  }
  EXPECT_THROW(ReadSensorOptions({{"read_noise_e", -3}}, "config.json"), InputError);
  SensorOptions options;
  options.enabled = false;
  options.exposure_jitter_pct = 1.5;
  options.full_well_e = 10000;
  options.read_noise_e = 2.5;
  options.gain = 1.25;
  options.gamma = 1.8;
  options.vignetting = 0.1;
  options.motion_blur_samples = 4;
  options.exposure_time_fraction = 0.25;
  options.rgb = true;
  const SensorOptions back = ReadSensorOptions(nlohmann::json::parse(ToJson(options).dump()), "round trip");
  EXPECT_EQ(ToJson(back), ToJson(options));
  EXPECT_EQ(back.motion_blur_samples, 4);
  EXPECT_TRUE(back.rgb);
  EXPECT_EQ(ToJson(ReadSensorOptions(nullptr, "defaults")), ToJson(SensorOptions{}));
}

}  // namespace
}  // namespace loopbench::sim
