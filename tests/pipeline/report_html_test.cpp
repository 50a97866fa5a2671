// report.html and clearance.png of a walk (pipeline/report_html.hpp, pipeline/figures.hpp), as a
// person sees them: exp1 walked with SSTA and RCA among the paper's obstacle models, the report
// written, then loaded in headless Debian chromium (SwiftShader WebGL). The page's self-test
// (#selftest: state, caught errors, distinct colours read back from its WebGL canvas) must say
// "done, no errors, not blank", and a screenshot's 3D area must show many colours. The same
// check must reject a page with a script error and a page whose view stays blank. Without
// chromium the browser tests skip, or fail under CI=true.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <regex>
#include <set>
#include <string>

#include <unistd.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/figures.hpp"
#include "pipeline/ground_truth.hpp"
#include "pipeline/obstacle_models.hpp"
#include "pipeline/report_html.hpp"
#include "tests/walking/walk_util.hpp"
#include "walking/walk.hpp"

namespace hurdle::pipeline {
namespace {

namespace fs = std::filesystem;
using walking::test::lola;
using walking::test::lola_collision;

const datasets::Scene& exp1() {
  static const datasets::Scene s = datasets::builtin_scene("exp1");
  return s;
}

// exp1 walked 2.4 m in 0.3 m steps with SSTA and RCA (as tests/pipeline/ground_truth_test.cpp).
const walking::WalkLog& walk() {
  static const walking::WalkLog log = [] {
    walking::WalkOptions o;
    o.avoidance = walking::Avoidance::kBoth;
    o.controller = walking::rca_controller_options();
    return walking::run_obstacle_walk(lola(), lola_collision(), 2.4, 0.3, obstacle_models(exp1()),
                                      o);
  }();
  return log;
}
const GroundTruthReport& truth() {
  static const GroundTruthReport r = check_ground_truth(exp1(), lola(), lola_collision(), walk());
  return r;
}

fs::path out_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("hurdle_report_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A stand-in for a perceived cloud: 3000 seeded points on the true box's surface (uniform over
// its triangles' vertices' convex combinations), 1 cm of noise.
std::vector<Eigen::Vector3d> cloud_on_the_box() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  const geometry::TriangleMesh m = exp1().obstacles.front().mesh_W(0.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3000; ++i) {
    const auto& t = m.triangles[static_cast<std::size_t>(i) % m.triangles.size()];
    double a = u(rng), b = u(rng);
    if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
    const auto& v = m.vertices;
    points.push_back(v[static_cast<std::size_t>(t[0])] +
                     a * (v[static_cast<std::size_t>(t[1])] - v[static_cast<std::size_t>(t[0])]) +
                     b * (v[static_cast<std::size_t>(t[2])] - v[static_cast<std::size_t>(t[0])]) +
                     Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return points;
}

// Writes exp1's report once (with the enclosing models as "perceived" SSVs and a cloud on the
// box, so that every layer of the page is drawn); its path.
const fs::path& report_path() {
  static const fs::path p = [] {
    ReportOptions o;
    o.truth = &truth();
    o.title = "hurdle walk: scene exp1";
    o.subtitle = "report_html_test";
    o.perceived_obstacles = obstacle_models(exp1(), 0.0, ObstacleModelKind::kEnclosing);
    o.perceived_points_W = cloud_on_the_box();
    const fs::path path = out_dir() / "report.html";
    write_report_html(from_walk(exp1(), lola(), lola_collision(), walk(), o), path.string());
    return path;
  }();
  return p;
}

// The page's data (the JSON in <script id="report-data">).
nlohmann::json page_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"report-data\">";
  const std::size_t a = html.find(open);
  if (a == std::string::npos) return nullptr;
  const std::size_t b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

TEST(ReportHtml, FromWalkHoldsTheWalkAtTheFrameRateAndItsLeastClearance) {
  ReportOptions o;
  o.truth = &truth();
  const ReportContent c = from_walk(exp1(), lola(), lola_collision(), walk(), o);
  ASSERT_EQ(c.segments.size(), lola_collision().segments.size());
  ASSERT_EQ(c.obstacle_meshes.size(), exp1().obstacles.size());
  EXPECT_EQ(c.obstacles.size(), walk().obstacle_models.size());
  const double duration = walk().samples.back().t - walk().samples.front().t;
  // 25 Hz and the last sample.
  EXPECT_NEAR(static_cast<double>(c.frames.size()), duration * 25.0 + 1.0, 2.0);
  EXPECT_DOUBLE_EQ(c.frames.back().t, walk().samples.back().t);
  for (const ReportFrame& f : c.frames) ASSERT_EQ(f.X_WB.size(), c.segments.size());
  // The clearance series keeps each interval's least value: its minimum is the walk's.
  ASSERT_FALSE(c.clearance_m.empty());
  double least = 1e9;
  for (const double v : c.clearance_m.front().values) least = std::min(least, v);
  EXPECT_DOUBLE_EQ(least, truth().min_clearance_m);
  EXPECT_GT(least, 0.0) << "exp1 with SSTA and RCA is walked without contact";
  EXPECT_EQ(c.series_t.size(), c.foot_paths_W[0].size());
  EXPECT_FALSE(c.decisions.empty());
  // Bad input is refused with what was expected.
  walking::WalkLog empty;
  EXPECT_THROW(from_walk(exp1(), lola(), lola_collision(), empty, o), std::invalid_argument);
  ReportOptions bad = o;
  bad.frame_rate_hz = 0.0;
  EXPECT_THROW(from_walk(exp1(), lola(), lola_collision(), walk(), bad), std::invalid_argument);
  ReportContent broken = c;
  broken.frames.front().X_WB.pop_back();
  EXPECT_THROW(write_report_html(broken, (out_dir() / "broken.html").string()),
               std::invalid_argument);
}

bool under_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

// A build without three.js (cmake warned) writes pages without the 3D view.
#define REQUIRE_3D_VIEW()                                                                    \
  if (!report_has_3d_view()) {                                                               \
    if (under_ci()) FAIL() << "this build has no three.js: run scripts/install-deps.sh";     \
    GTEST_SKIP() << "this build has no three.js (run scripts/install-deps.sh, then cmake): " \
                    "the 3D view's checks are skipped";                                      \
  }

TEST(ReportHtml, ThePageIsOneFileThatFetchesNothing) {
  REQUIRE_3D_VIEW();
  const std::string html = read_text(report_path());
  // Nothing is loaded from elsewhere: no src/href attributes, no stylesheet links, no imports.
  EXPECT_EQ(html.find(" src="), std::string::npos);
  EXPECT_EQ(html.find(" href="), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("import("), std::string::npos);
  EXPECT_NE(html.find("REVISION"), std::string::npos) << "three.js is inline";
  const nlohmann::json d = page_data(html);
  ASSERT_TRUE(d.is_object());
  EXPECT_EQ(d["segments"].size(), lola_collision().segments.size());
  EXPECT_EQ(d["frames"]["poses"].size(), 7 * d["segments"].size() * d["frames"]["t"].size());
  EXPECT_EQ(d["meshes"].size(), 1u);
  EXPECT_EQ(d["cloud"].size(), 3u * 3000u);
  EXPECT_EQ(d["perceived"].size(), 1u);
  std::printf("report.html: %.0f kB, %zu frames\n", static_cast<double>(html.size()) / 1024.0,
              d["frames"]["t"].size());
  EXPECT_LT(html.size(), 6u << 20) << "the page should stay small";
}

TEST(ReportHtml, ClearancePngShowsTheCurves) {
  const fs::path dir = out_dir();
  write_clearance_figure(walk(), truth(), dir.string());
  const cv::Mat img = cv::imread((dir / "clearance.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 1200);
  EXPECT_EQ(img.rows, 560);
  // The true clearance's blue (30, 90, 220) and the SSV clearance's orange (240, 140, 0).
  int blue = 0, orange = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);  // BGR
      blue += std::abs(p[0] - 220) < 30 && std::abs(p[1] - 90) < 30 && std::abs(p[2] - 30) < 30;
      orange += std::abs(p[0] - 0) < 40 && std::abs(p[1] - 140) < 30 && std::abs(p[2] - 240) < 30;
    }
  }
  EXPECT_GT(blue, 500);
  EXPECT_GT(orange, 200);
  walking::WalkLog shorter = walk();
  shorter.samples.pop_back();
  EXPECT_THROW(write_clearance_figure(shorter, truth(), dir.string()), std::invalid_argument);
}

// ---- In the browser ----------------------------------------------------------------------

std::string chromium_path() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (fs::exists(p)) return p;
  }
  return "";
}

#define REQUIRE_CHROMIUM()                                                                  \
  REQUIRE_3D_VIEW();                                                                        \
  const std::string chromium = chromium_path();                                             \
  if (chromium.empty()) {                                                                   \
    if (under_ci()) FAIL() << "chromium is not installed: run scripts/install-deps.sh";     \
    GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh installs it); the " \
                    "browser checks of report.html are skipped";                            \
  }

// Runs headless chromium on `page` with `what` (--dump-dom or --screenshot=...); stdout to `out`.
int run_chromium(const std::string& chromium, const fs::path& page, const std::string& what,
                 const fs::path& out) {
  const fs::path profile = out_dir() / "chromium-profile";
  const std::string cmd = "timeout 120 " + chromium +
                          " --headless --no-sandbox --disable-gpu --use-angle=swiftshader"
                          " --enable-unsafe-swiftshader --no-first-run --disable-extensions"
                          " --user-data-dir=" +
                          profile.string() + " --window-size=1200,900 --hide-scrollbars " + what +
                          " file://" + page.string() + " > " + out.string() + " 2> " +
                          out.string() + ".log";
  return std::system(cmd.c_str());
}

struct SelfTest {
  std::string state, view, errors_text;
  int errors = -1, colours = -1;
};

// The #selftest element of the page as chromium left it.
SelfTest self_test(const std::string& chromium, const fs::path& page) {
  const fs::path dom = page.string() + ".dom.html";
  const int rc = run_chromium(chromium, page, "--dump-dom", dom);
  EXPECT_EQ(rc, 0) << "chromium failed: " << read_text(dom.string() + ".log");
  // The element alone (std::regex recurses per character: keep its input short).
  const std::string dump = read_text(dom);
  const std::size_t at = dump.find("<div id=\"selftest\"");
  const std::string text = at == std::string::npos ? "" : dump.substr(at, 4000);
  SelfTest s;
  std::smatch m;
  const std::regex element("<div id=\"selftest\"([^>]*)>([^<]*)</div>");
  if (!std::regex_search(text, m, element)) return s;
  const std::string attrs = m[1];
  s.errors_text = m[2];
  auto attr = [&](const std::string& name) {
    std::smatch a;
    const std::regex r(" data-" + name + "=\"([^\"]*)\"");
    return std::regex_search(attrs, a, r) ? std::string(a[1]) : std::string();
  };
  s.state = attr("state");
  s.view = attr("view");
  const std::string e = attr("errors"), c = attr("colours");
  s.errors = e.empty() ? -1 : std::stoi(e);
  s.colours = c.empty() ? -1 : std::stoi(c);
  return s;
}

// What a person would call a working page: loaded, no errors, a 3D view with content.
testing::AssertionResult page_works(const SelfTest& s) {
  if (s.state != "done")
    return testing::AssertionFailure()
           << "page state '" << s.state << "' (errors: " << s.errors_text << ")";
  if (s.errors != 0) return testing::AssertionFailure() << s.errors << " errors: " << s.errors_text;
  if (s.view != "webgl") return testing::AssertionFailure() << "no WebGL view ('" << s.view << "')";
  if (s.colours < 50)
    return testing::AssertionFailure() << "3D view blank: " << s.colours << " colours";
  return testing::AssertionSuccess() << s.colours << " colours, no errors";
}

TEST(ReportHtmlBrowser, LoadsWithoutErrorsAndDrawsTheScene) {
  REQUIRE_CHROMIUM();
  const auto start = std::chrono::steady_clock::now();
  const SelfTest s = self_test(chromium, report_path());
  EXPECT_TRUE(page_works(s));
  std::printf("self-test: state %s, view %s, %d errors, %d colours\n", s.state.c_str(),
              s.view.c_str(), s.errors, s.colours);

  // The screenshot: the 3D view (left card, below the header) shows many colours.
  const fs::path shot = report_path().parent_path() / "report.png";
  ASSERT_EQ(run_chromium(chromium, report_path(), "--screenshot=" + shot.string(),
                         shot.string() + ".out"),
            0);
  const cv::Mat img = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << "no screenshot at " << shot;
  std::set<int> colours;
  for (int y = 90; y < std::min(img.rows, 520); y += 2) {
    for (int x = 20; x < std::min(img.cols, 700); x += 2) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      colours.insert((p[0] >> 2) << 12 | (p[1] >> 2) << 6 | (p[2] >> 2));
    }
  }
  EXPECT_GT(colours.size(), 50u) << "the 3D view in " << shot << " looks blank";
  std::printf("screenshot %s: %zu colours in the 3D view; browser checks took %.1f s\n",
              shot.c_str(), colours.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

TEST(ReportHtmlBrowser, TheCheckRejectsABrokenPageAndABlankView) {
  REQUIRE_CHROMIUM();
  const std::string html = read_text(report_path());
  auto variant = [&](const std::string& name, const std::string& what, const std::string& with) {
    std::string text = html;
    const std::size_t at = text.find(what);
    EXPECT_NE(at, std::string::npos) << what;
    if (at != std::string::npos) text.replace(at, what.size(), with);
    const fs::path p = report_path().parent_path() / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  };
  // A script error: the page's code calls something that does not exist.
  const SelfTest broken = self_test(
      chromium, variant("broken.html", "new THREE.WebGLRenderer(", "new THREE.NoSuchRenderer("));
  EXPECT_FALSE(page_works(broken));
  EXPECT_GE(broken.errors, 1);
  // A view that never draws the scene.
  const SelfTest blank = self_test(
      chromium, variant("blank.html", "renderer.render(scene, camera);", "renderer.clear();"));
  EXPECT_FALSE(page_works(blank));
  EXPECT_EQ(blank.errors, 0);
  EXPECT_LT(blank.colours, 50);
}

}  // namespace
}  // namespace hurdle::pipeline
