// Each rule of the CommonRoad reader broken once in the small test scene: an imapsim::Error
// naming the file, the element and its id (and the line where the reader knows it).
#include <gtest/gtest.h>

#include "env/io/commonroad/commonroad_xml.h"
#include "tests/env/io/commonroad/commonroad_test_doc.h"
#include "tests/support/expect_error.h"

namespace imapsim {
namespace {

using testing::commonroad_test_doc;
using testing::edit_in;
using testing::error_of;

const std::string kCar = "<dynamicObstacle id=\"100\">";
const std::string kWalker = "<dynamicObstacle id=\"101\">";
const std::string kLanelet2 = "<lanelet id=\"2\">";

std::string error_for(const std::string& doc) {
  return error_of([&] { parse_commonroad_xml(doc, "bad.xml"); });
}

TEST(CommonRoadErrors, TheUneditedSceneLoads) { EXPECT_NO_THROW(parse_commonroad_xml(commonroad_test_doc(), "bad.xml")); }

TEST(CommonRoadErrors, MalformedXmlNamesLineAndEnclosingObstacle) {
  const std::string doc = commonroad_test_doc();
  const std::string cut = doc.substr(0, doc.find("<time><exact>4</exact>", doc.find(kWalker)));
  const std::string e = error_for(cut);
  EXPECT_HAS(e, "bad.xml: line ");
  EXPECT_HAS(e, "malformed XML");
  EXPECT_HAS(e, "dynamicObstacle 101");
  EXPECT_HAS(error_for(edit_in(doc, kCar, "</type>", "</tipe>")), "mismatched tag");
  EXPECT_HAS(error_for(""), "malformed XML");
}

TEST(CommonRoadErrors, DocumentLevelRules) {
  const std::string doc = commonroad_test_doc();
  EXPECT_HAS(error_for(edit_in(doc, "<commonRoad", "timeStepSize=\"0.1\"", "timeStepSize=\"0.2\"")),
             "timeStepSize=\"0.2\" is not supported");
  EXPECT_HAS(error_for(edit_in(doc, "<commonRoad", " timeStepSize=\"0.1\"", "")), "without a timeStepSize");
  EXPECT_HAS(error_for(edit_in(doc, "<commonRoad", "\"2020a\"", "\"2018b\"")), "commonRoadVersion=\"2018b\" is not supported");
  EXPECT_HAS(error_for("<?xml version=\"1.0\"?><osm version=\"0.6\"/>"), "root element is <osm>, not <commonRoad>");
  const std::string doctype = "<?xml version=\"1.0\"?><!DOCTYPE commonRoad [<!ENTITY a \"aaaa\">]>" +
                              doc.substr(doc.find("<commonRoad "));
  EXPECT_HAS(error_for(doctype), "DOCTYPE declaration is refused");
}

TEST(CommonRoadErrors, MapRules) {
  const std::string doc = commonroad_test_doc();
  // A missing bound.
  const auto from = doc.find("<leftBound>", doc.find(kLanelet2));
  std::string no_left = doc;
  no_left.erase(from, doc.find("</leftBound>", from) + 12 - from);
  std::string e = error_for(no_left);
  EXPECT_HAS(e, "bad.xml: lanelet 2 (line 11)");  // lanelet 1 takes lines 5 to 10
  EXPECT_HAS(e, "missing <leftBound>");
  e = error_for(edit_in(doc, kLanelet2, "<point><x>20</x><y>7</y></point>", ""));
  EXPECT_HAS(e, "lanelet 2");
  EXPECT_HAS(e, "<leftBound> has 1 point(s)");
  e = error_for(edit_in(doc, "<lanelet id=\"1\">", "<successor ref=\"3\"/>", "<successor ref=\"9\"/>"));
  EXPECT_HAS(e, "lanelet 1");
  EXPECT_HAS(e, "<successor ref=\"9\"> names no lanelet");
  e = error_for(edit_in(doc, kLanelet2, "<lanelet id=\"2\">", "<lanelet id=\"1\">"));
  EXPECT_HAS(e, "lanelet 1");
  EXPECT_HAS(e, "duplicate lanelet id");
  EXPECT_HAS(error_for(edit_in(doc, kLanelet2, " id=\"2\"", "")), "<lanelet> without a 'id' attribute");
  EXPECT_HAS(error_for(edit_in(doc, kLanelet2, " id=\"2\"", " id=\"two\"")), "id=\"two\" is not an integer");
  e = error_for(edit_in(doc, kLanelet2, "drivingDir=\"same\"", "drivingDir=\"up\""));
  EXPECT_HAS(e, "lanelet 2");
  EXPECT_HAS(e, "drivingDir=\"up\"");
}

TEST(CommonRoadErrors, ObstacleRules) {
  const std::string doc = commonroad_test_doc();
  // A missing trajectory.
  std::string no_trajectory = doc;
  const auto t0 = no_trajectory.find("<trajectory>", no_trajectory.find(kWalker));
  no_trajectory.erase(t0, no_trajectory.find("</trajectory>", t0) + 13 - t0);
  std::string e = error_for(no_trajectory);
  EXPECT_HAS(e, "bad.xml: dynamicObstacle 101 (line ");
  EXPECT_HAS(e, "missing <trajectory>");
  // An unknown shape and an unknown type.
  e = error_for(edit_in(doc, kWalker, "<circle><radius>0.4</radius></circle>", "<polygon>" + testing::cr_point(0, 0) + "</polygon>"));
  EXPECT_HAS(e, "dynamicObstacle 101");
  EXPECT_HAS(e, "unknown shape <polygon>");
  e = error_for(edit_in(doc, kCar, "<type>car</type>", "<type>spaceship</type>"));
  EXPECT_HAS(e, "dynamicObstacle 100");
  EXPECT_HAS(e, "unknown obstacle type \"spaceship\"");
  EXPECT_HAS(error_for(edit_in(doc, kCar, "<type>car</type>", "")), "missing <type>");
  EXPECT_HAS(error_for(edit_in(doc, kCar, "<length>4.500000</length>", "")), "shape without <length>");
  EXPECT_HAS(error_for(edit_in(doc, kCar, "<width>1.800000</width>", "<width>-1</width>")), "<width> -1 is outside (0, 100] m");
  // Time steps out of order: step 3 written as 5.
  e = error_for(edit_in(doc, kCar, "<time><exact>3</exact>", "<time><exact>5</exact>"));
  EXPECT_HAS(e, "dynamicObstacle 100");
  EXPECT_HAS(e, "time steps out of order: 5 follows 2");
  e = error_for(edit_in(doc, kCar, "<time><exact>0</exact>", "<time><exact>99999999</exact>"));
  EXPECT_HAS(e, "time step 99999999 is outside");
  // Recorded states need exact values and points.
  e = error_for(edit_in(doc, kCar, "<exact>10</exact>", "<intervalStart>9</intervalStart><intervalEnd>11</intervalEnd>"));
  EXPECT_HAS(e, "dynamicObstacle 100");
  EXPECT_HAS(e, "<velocity> is an interval");
  e = error_for(edit_in(doc, kCar, "<position><point>", "<position><circle><radius>1</radius></circle><point>"));
  EXPECT_HAS(e, "<position> holds <circle>");
  e = error_for(edit_in(doc, kWalker, "<x>30</x>", "<x>nan</x>"));
  EXPECT_HAS(e, "dynamicObstacle 101");
  EXPECT_HAS(e, "<x> \"nan\" is not a finite number");
  EXPECT_HAS(error_for(edit_in(doc, kWalker, "<x>30</x>", "<x>1e300</x>")), "is beyond 1e6 m");
  EXPECT_HAS(error_for(edit_in(doc, kWalker, "<x>30</x>", "")), "<point> without <x>");
  EXPECT_HAS(error_for(edit_in(doc, kWalker, "<velocity><exact>1.5</exact></velocity>", "")), "missing <velocity>");
  EXPECT_HAS(error_for(edit_in(doc, kWalker, "</orientation>", "</orientation><orientation><exact>1</exact></orientation>")),
             "more than one <orientation>");
  e = error_for(edit_in(doc, kWalker, kWalker, "<dynamicObstacle id=\"100\">"));
  EXPECT_HAS(e, "dynamicObstacle 100");
  EXPECT_HAS(e, "duplicate obstacle id");
  e = error_for(edit_in(doc, "<staticObstacle id=\"200\">", "<orientation><exact>0.5</exact></orientation>", ""));
  EXPECT_HAS(e, "staticObstacle 200");
  EXPECT_HAS(e, "missing <orientation>");
}

TEST(CommonRoadErrors, SceneWithoutTraffic) {
  std::string doc = commonroad_test_doc();
  const auto from = doc.find(kCar);
  doc.erase(from, doc.find("<staticObstacle") - from);
  EXPECT_HAS(error_for(doc), "bad.xml: no <dynamicObstacle>");
}

}  // namespace
}  // namespace imapsim
