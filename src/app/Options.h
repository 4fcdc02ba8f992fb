// Parsed command-line options shared by render and bench (docs/design.md §6).
#pragma once
#include <array>
#include <optional>
#include <string>

#include "app/Frame.h"
#include "render/RenderSettings.h"

namespace br {

struct Options {
  SceneOptions scene;
  RenderSettings render;
  std::string out = "brickray.png";
  std::string size = "1024x933";
  int width = 1024, height = 933;
  std::string viewFile;
  double azimuth = 0, elevation = 0, zoom = 1;
  std::optional<bool> perspective;  // unset: the view's own (default perspective)
  std::string background = "0,0,0";
  std::array<float, 3> backgroundRgb{0, 0, 0};
  int threads = 0;  // 0: every core
  std::string compositor = "auto", rendererName = "brickray", simd = "native";
  std::string io;  // --io as given; empty: not given, which reads collectively
  std::string stats;
  std::string scale;                   // --scale SX,SY,SZ: View3D axis3DScales
  std::string memoryCheck = "on";      // --memory-check on|off
  std::string assignment = "spread";   // --brick-assignment spread|contiguous
  std::string opacityExchange = "on";  // --opacity-exchange on|off
  int frames = 36;
  // serve (docs/serve.md)
  int port = 8080;
  std::string bind = "127.0.0.1";
  double targetMs = 50;  // interactive frame time the resolution adapts to
  std::string viewer;    // --viewer DIR: another viewer folder than the installed one
  bool force = false;
  bool quiet = false;
};

// Checks option values that CLI11 cannot (sizes, names); throws UsageError.
void validate(Options& o);
// The view of the frame: the view file or VisIt's default for the volume, then the flags.
View3D initialView(const Options& o, const Scene& s);

// Collective over comm: every rank runs them; rank 0 writes files and prints.
int runRender(Options& o, Communicator& comm);
int runBench(Options& o, Communicator& comm);
// Serves the viewer until SIGINT or SIGTERM (src/app/Serve.cpp); 0 on a clean stop.
int runServe(Options& o, Communicator& comm);

}  // namespace br
