// The state protocol: partial states merge key by key (view, transfer and options one level
// deeper); a whole state is checked key by key; stateJson and parseState round-trip.
#include <gtest/gtest.h>

#include "composite/Compositor.h"
#include "core/Error.h"
#include "serve/Protocol.h"

namespace br {
namespace {

StateRules rules() {
  StateRules r;
  r.timeSteps = 2;
  r.variables = {"a", "b"};
  r.variable = "a";
  r.compositors = compositorNames();
  return r;
}

FrameState sample() {
  FrameState f;
  f.view.focus = {1, 2, 3};
  f.view.parallelScale = 4;
  f.transfer.colormap = "viridis";
  f.transfer.opacity = "ramp:0.1,0.9,0.5";
  f.transfer.range = rangeText(0.25, 7.5);
  f.samplingRate = 2, f.ert = 0.9, f.shade = true, f.skipEmpty = false;
  f.background = {0.1, 0.2, 0.3};
  f.compositor = "binary-swap";
  f.width = 300, f.height = 200, f.timeStep = 1, f.variable = "b";
  return f;
}

TEST(Protocol, RoundTrips) {
  const FrameState f = sample();
  const FrameState g = parseState(stateJson(f), rules());
  EXPECT_EQ(stateJson(g), stateJson(f));
  EXPECT_EQ(g.transfer.range, f.transfer.range);
  EXPECT_EQ(g.view.parallelScale, 4);
  EXPECT_EQ(g.width, 300);
  EXPECT_EQ(g.variable, "b");
}

TEST(Protocol, MergesOneLevelDeeper) {
  const Json s = stateJson(sample());
  const Json m = mergeState(s, Json::parse(R"({"view":{"imageZoom":2},"options":{"shade":false},
      "transfer":{"opacity":"flat:0.1"},"size":[10,20]})"));
  EXPECT_EQ(m["view"]["imageZoom"], 2);
  EXPECT_EQ(m["view"]["focus"], s["view"]["focus"]);
  EXPECT_EQ(m["options"]["shade"], false);
  EXPECT_EQ(m["options"]["compositor"], "binary-swap");
  EXPECT_EQ(m["transfer"]["colormap"], "viridis");
  EXPECT_EQ(m["size"], Json::parse("[10,20]"));
  EXPECT_NO_THROW(parseState(m, rules()));
  EXPECT_THROW(mergeState(s, Json::parse("5")), InputError);
  EXPECT_THROW(mergeState(s, Json::parse(R"({"view":3})")), InputError);
}

TEST(Protocol, RefusesBadStatesNamingTheKey) {
  const Json s = stateJson(sample());
  const std::pair<const char*, const char*> bad[] = {
      {R"({"bogus":1})", "bogus"},
      {R"({"view":{"imageZoom":"x"}})", "imageZoom"},
      {R"({"view":{"viewNormal":[0,0,0]}})", "viewNormal"},
      {R"({"view":{"axis3DScales":[1,1,2]}})", "axis3DScales"},
      {R"({"view":{"shear":[0,0,1]}})", "shear"},
      {R"({"transfer":{"colormap":"/etc/passwd.json"}})", "colormap"},
      {R"({"transfer":{"colormap":{"RGBPoints":[0,2,0,0]}}})", "colour map"},
      {R"({"transfer":{"opacity":"wiggle"}})", "transfer function"},
      {R"({"transfer":{"range":[2,1]}})", "range"},
      {R"({"transfer":{"range":"0:1"}})", "range"},
      {R"({"transfer":{"x":1}})", "x"},
      {R"({"options":{"samplingRate":0}})", "samplingRate"},
      {R"({"options":{"samplingRate":65}})", "samplingRate"},
      {R"({"options":{"ert":1.5}})", "ert"},
      {R"({"options":{"shade":1}})", "shade"},
      {R"({"options":{"background":[0,0,2]}})", "background"},
      {R"({"options":{"background":[0,0]}})", "background"},
      {R"({"options":{"compositor":"nope"}})", "compositor"},
      {R"({"size":[8193,10]})", "size"},
      {R"({"size":[0,10]})", "size"},
      {R"({"size":[10.5,10]})", "size"},
      {R"({"timeStep":2})", "timeStep"},
      {R"({"timeStep":-1})", "timeStep"},
      {R"({"variable":"c"})", "variable"},
  };
  for (const auto& [partial, key] : bad) {
    try {
      parseState(mergeState(s, Json::parse(partial)), rules());
      ADD_FAILURE() << partial << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
  Json missing = s;
  missing.erase("size");
  EXPECT_THROW(parseState(missing, rules()), InputError);
}

TEST(Protocol, ParaViewObjectsStayObjects) {
  Json s = stateJson(sample());
  s["transfer"]["colormap"] = Json::parse(R"({"RGBPoints":[0,0,0,1,1,1,0,0],"ColorSpace":"Lab"})");
  const FrameState f = parseState(s, rules());
  EXPECT_FALSE(f.transfer.colormapJson.empty());
  EXPECT_EQ(stateJson(f)["transfer"]["colormap"], s["transfer"]["colormap"]);
}

}  // namespace
}  // namespace br
