// scrim serve's frame request (src/app/view_request.cpp): what a client may ask for, parsed
// strictly; the time step of a series (issues 35 and 36) in range, refused on a single volume.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scrim/base/error.hpp"
#include "view_request.hpp"

namespace scrim::app {
namespace {

using ::testing::HasSubstr;

std::string refusal(const std::string& json, int64_t steps = 1) {
  try {
    (void)parse_view_request(json, steps);
  } catch (const Error& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ViewRequest, ParsesTheCameraSizeAndInteracting) {
  const ViewRequest r =
      parse_view_request(R"({"azimuth": 30, "elevation": -10, "zoom": 1.5, "width": 320, "height": 200, "interacting": true})");
  EXPECT_EQ(*r.azimuth, 30);
  EXPECT_EQ(*r.elevation, -10);
  EXPECT_EQ(*r.zoom, 1.5);
  EXPECT_EQ(*r.width, 320);
  EXPECT_EQ(*r.height, 200);
  EXPECT_TRUE(r.interacting);
  EXPECT_FALSE(r.time_step);
}

TEST(ViewRequest, RefusesUnknownKeysPathsAndBadValues) {
  EXPECT_THAT(refusal(R"({"path": "/etc/passwd"})"), HasSubstr("unknown key 'path'"));
  EXPECT_THAT(refusal("[1, 2]"), HasSubstr("JSON object"));
  EXPECT_THAT(refusal("{"), HasSubstr("not valid JSON"));
  EXPECT_THAT(refusal(R"({"elevation": 95})"), HasSubstr("'elevation' must be a number in [-89, 89]"));
  EXPECT_THAT(refusal(R"({"width": 5000})"), HasSubstr("'width'"));
  EXPECT_THAT(refusal(R"({"preset": "../../x"})"), HasSubstr("built-in preset"));
  EXPECT_THAT(refusal(R"({"opacity": [0, 0, 0, 1]})"), HasSubstr("increasing x"));
}

TEST(ViewRequest, TakesATimeStepOfTheSeries) {
  EXPECT_EQ(*parse_view_request(R"({"time_step": 0})", 5).time_step, 0);
  EXPECT_EQ(*parse_view_request(R"({"time_step": 4, "azimuth": 10})", 5).time_step, 4);
}

TEST(ViewRequest, RefusesAStepOutsideTheSeries) {
  for (const char* bad : {R"({"time_step": 5})", R"({"time_step": -1})", R"({"time_step": 1.5})",
                          R"({"time_step": "2"})", R"({"time_step": null})", R"({"time_step": 18446744073709551615})"})
    EXPECT_THAT(refusal(bad, 5), HasSubstr("'time_step' must be a step index from 0 to 4 (the series has 5 steps)"))
        << bad;
}

TEST(ViewRequest, OnASingleVolumeOnlyStepZero) {
  EXPECT_EQ(*parse_view_request(R"({"time_step": 0})").time_step, 0);
  EXPECT_THAT(refusal(R"({"time_step": 1})"), HasSubstr("'time_step' must be 0: the server was started on a single "
                                                          "volume, not a time series"));
}

}  // namespace
}  // namespace scrim::app
