// Static files stay inside the viewer folder: traversal, absolute paths, backslashes, NUL and
// symlinks out are refused; files and links inside are served.
#include <gtest/gtest.h>

#include <fstream>

#include "serve/StaticFiles.h"

namespace br {
namespace {
namespace fs = std::filesystem;

class StaticFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    base = fs::temp_directory_path() / ("brickray-static-" + std::to_string(::getpid()));
    fs::remove_all(base);
    fs::create_directories(base / "viewer/js");
    std::ofstream(base / "viewer/index.html") << "page";
    std::ofstream(base / "viewer/js/app.js") << "js";
    std::ofstream(base / "secret.txt") << "secret";
    fs::create_symlink(base / "secret.txt", base / "viewer/out.txt");
    fs::create_directory_symlink(base, base / "viewer/up");
    fs::create_symlink("index.html", base / "viewer/in.html");
    root = fs::canonical(base / "viewer");
  }
  void TearDown() override { fs::remove_all(base); }
  fs::path base, root;
};

TEST_F(StaticFiles, ServesFilesInside) {
  EXPECT_EQ(resolveStatic(root, "/"), root / "index.html");
  EXPECT_EQ(resolveStatic(root, "/index.html"), root / "index.html");
  EXPECT_EQ(resolveStatic(root, "/js/app.js"), root / "js/app.js");
  EXPECT_EQ(resolveStatic(root, "/./js/app.js"), root / "js/app.js");
  EXPECT_EQ(resolveStatic(root, "/in.html"), root / "index.html");  // a link inside
}

TEST_F(StaticFiles, RefusesEverythingElse) {
  for (const char* p :
       {"/../secret.txt", "/js/../../secret.txt", "/js/..", "/..", "//etc/passwd", "/js//app.js",
        "/..\\secret.txt", "/js\\app.js", "/out.txt", "/up/secret.txt", "/js", "/js/", "/nope.html",
        "", "index.html", "/etc/passwd"})
    EXPECT_EQ(resolveStatic(root, p), std::nullopt) << p;
  EXPECT_EQ(resolveStatic(root, std::string("/index.html\0.png", 16)), std::nullopt);
}

TEST(MimeType, ByExtension) {
  EXPECT_EQ(mimeType("a.html"), "text/html; charset=utf-8");
  EXPECT_EQ(mimeType("a/b.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mimeType("a.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mimeType("a.json"), "application/json");
  EXPECT_EQ(mimeType("a.bin"), "application/octet-stream");
}

}  // namespace
}  // namespace br
