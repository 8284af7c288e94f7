#include "io/render3d.hpp"

#include <cairo.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "core/errors.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

using V3 = std::array<double, 3>;

V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 mul(const V3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V3 unit(const V3& a) { return mul(a, 1.0 / std::sqrt(dot(a, a))); }

constexpr double kDeg = std::numbers::pi / 180.0;
// The camera looks from the front (-y) and from above; the wedge faces it.
constexpr double kCameraAzimuth = -90.0 * kDeg;
constexpr double kCameraElevation = 40.0 * kDeg;
// Camera distance in units of the footprint's half size: enough perspective to
// read depth, not so much that the far rim shrinks away.
constexpr double kCameraDistance = 2.6;
constexpr double kMargin = 1.04;
constexpr int kTimeoutSeconds = 1800;

bool is_box(const RenderScene3D& s) { return s.depth > 0.0; }

// Centre line of the container, about which the wedge is cut.
std::array<double, 2> centre_of(const RenderScene3D& s) {
  if (is_box(s)) return {s.radius, 0.5 * s.depth};
  return {0.0, 0.0};
}

double half_size(const RenderScene3D& s) {
  return is_box(s) ? std::hypot(s.radius, 0.5 * s.depth) : s.radius;
}

double wedge_half(const RenderScene3D& s) { return 0.5 * std::clamp(s.wedge_degrees, 0.0, 359.0) * kDeg; }

// Whether a point (x, y) lies in the removed sector.
bool in_wedge(const RenderScene3D& s, double x, double y) {
  const double half = wedge_half(s);
  if (half <= 0.0) return false;
  const auto c = centre_of(s);
  const double dx = x - c[0], dy = y - c[1];
  if (dx == 0.0 && dy == 0.0) return false;
  double d = std::atan2(dy, dx) - kCameraAzimuth;
  d = std::remainder(d, 2.0 * std::numbers::pi);
  return std::abs(d) < half;
}

// The perspective camera: location, unit forward/right/up, and the half extents of
// the image plane at unit distance.
struct Camera {
  V3 at, f, r, u;
  double hu = 1, hv = 1;
};

// Outline points of what stays after the cut (the container's rim outside the wedge
// plus its axis), top and bottom: the camera is fitted to these.
std::vector<V3> outline(const RenderScene3D& s) {
  std::vector<std::array<double, 2>> rim;
  const auto c = centre_of(s);
  constexpr int n = 240;
  if (is_box(s)) {
    const double W = 2.0 * s.radius, D = s.depth;
    for (int k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / n;
      rim.push_back({t * W, 0.0});
      rim.push_back({t * W, D});
      rim.push_back({0.0, t * D});
      rim.push_back({W, t * D});
    }
  } else {
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * std::numbers::pi * k / n;
      rim.push_back({s.radius * std::cos(a), s.radius * std::sin(a)});
    }
  }
  std::vector<V3> pts;
  for (const auto& p : rim)
    if (!in_wedge(s, p[0], p[1]))
      for (double z : {s.z_min, s.z_max}) pts.push_back({p[0], p[1], z});
  for (double z : {s.z_min, s.z_max}) pts.push_back({c[0], c[1], z});
  return pts;
}

Camera camera_for(const RenderScene3D& s) {
  const auto c = centre_of(s);
  const V3 target{c[0], c[1], 0.5 * (s.z_min + s.z_max)};
  const double dist = kCameraDistance * std::max(half_size(s), s.z_max - s.z_min);
  const V3 dir{std::cos(kCameraElevation) * std::cos(kCameraAzimuth),
               std::cos(kCameraElevation) * std::sin(kCameraAzimuth), std::sin(kCameraElevation)};
  Camera cam;
  cam.at = add(target, mul(dir, dist));
  cam.f = unit(sub(target, cam.at));
  const auto pts = outline(s);
  // Turn the view until the outline is centred in the picture (a few fixed-point
  // steps converge: the outline moves little as the view turns).
  for (int iter = 0; iter < 6; ++iter) {
    cam.r = unit(cross(cam.f, V3{0, 0, 1}));
    cam.u = cross(cam.r, cam.f);
    double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
    for (const auto& p : pts) {
      const V3 d = sub(p, cam.at);
      const double w = dot(d, cam.f);
      const double pu = dot(d, cam.r) / w, pv = dot(d, cam.u) / w;
      u0 = std::min(u0, pu); u1 = std::max(u1, pu);
      v0 = std::min(v0, pv); v1 = std::max(v1, pv);
    }
    cam.hu = kMargin * 0.5 * (u1 - u0);
    cam.hv = kMargin * 0.5 * (v1 - v0);
    cam.f = unit(add(cam.f, add(mul(cam.r, 0.5 * (u0 + u1)), mul(cam.u, 0.5 * (v0 + v1)))));
  }
  cam.r = unit(cross(cam.f, V3{0, 0, 1}));
  cam.u = cross(cam.r, cam.f);
  return cam;
}

void check_scene(const RenderScene3D& s, int width_px) {
  if (width_px < 64 || width_px > 16384)
    throw std::invalid_argument(fmt::format("render: picture width {} outside [64, 16384]", width_px));
  if (!(s.radius > 0.0) || !(s.z_max > s.z_min) || s.depth < 0.0)
    throw std::invalid_argument("render: empty 3D scene extent");
  if (s.kind.size() != s.spheres.size())
    throw std::invalid_argument("render: kind and spheres differ in length");
}

std::string vec(const V3& v) { return fmt::format("<{:.6g},{:.6g},{:.6g}>", v[0], v[1], v[2]); }

// The removed wedge as a POV-Ray object: two half-spaces through the centre line
// (intersected for a wedge up to 180 degrees, joined beyond). Inside a POV-Ray
// plane is the side with normal . p < offset.
std::string wedge_object(const RenderScene3D& s) {
  const double half = wedge_half(s);
  const double a1 = kCameraAzimuth - half, a2 = kCameraAzimuth + half;
  // Points counter-clockwise of edge 1 and clockwise of edge 2.
  const V3 n1{std::sin(a1), -std::cos(a1), 0.0};
  const V3 n2{-std::sin(a2), std::cos(a2), 0.0};
  const auto c = centre_of(s);
  return fmt::format("{} {{ plane {{ {}, 0 }} plane {{ {}, 0 }} translate <{:.6g},{:.6g},0> }}",
                     half <= 0.5 * std::numbers::pi ? "intersection" : "union", vec(n1), vec(n2),
                     c[0], c[1]);
}

// sRGB components, as POV-Ray's `srgb` keyword takes them.
constexpr const char* kSmallColour = "srgb <0.80, 0.85, 0.92>";
constexpr const char* kLargeColour = "srgb <0.16, 0.16, 0.19>";
constexpr const char* kBaseColour = "srgb <0.80, 0.42, 0.10>";

}  // namespace

int render_height_3d(const RenderScene3D& scene, int width_px) {
  check_scene(scene, width_px);
  const Camera cam = camera_for(scene);
  return std::clamp(static_cast<int>(std::lround(width_px * cam.hv / cam.hu)), 16, 16384);
}

std::string povray_scene_3d(const RenderScene3D& s, int width_px, int height_px) {
  check_scene(s, width_px);
  const Camera cam = camera_for(s);
  // Stretch the image plane to the picture's aspect ratio, keeping the fit.
  double hu = cam.hu, hv = cam.hv;
  const double aspect = static_cast<double>(height_px) / width_px;
  if (hv / hu < aspect) hv = hu * aspect; else hu = hv / aspect;

  std::string o;
  o.reserve(64 * s.spheres.size() + 64 * (s.base_rings.size() + s.base_rods.size()) + 4096);
  auto out = std::back_inserter(o);
  fmt::format_to(out,
                 "// granseg 3D snapshot; world coordinates, z up.\n"
                 "#version 3.7;\n"
                 "global_settings {{ assumed_gamma 1.0 max_trace_level 4 }}\n"
                 "background {{ color rgb 1 }}\n"
                 "camera {{ perspective location {} direction {} right {} up {} }}\n",
                 vec(cam.at), vec(cam.f), vec(mul(cam.r, 2.0 * hu)), vec(mul(cam.u, 2.0 * hv)));
  // A key light over the camera's left shoulder casts the shadows that separate the
  // layers; a shadowless fill from the camera keeps the cut faces readable.
  const double L = 4.0 * kCameraDistance * std::max(half_size(s), s.z_max - s.z_min);
  const auto c = centre_of(s);
  const V3 key = add(V3{c[0], c[1], s.z_max},
                     mul(unit(V3{-0.6, -0.5, 1.0}), L));
  fmt::format_to(out,
                 "light_source {{ {} color rgb 0.85 }}\n"
                 "light_source {{ {} color rgb 0.45 shadowless }}\n",
                 vec(key), vec(add(cam.at, mul(cam.u, 0.2 * L))));
  fmt::format_to(out,
                 "#declare T_small = texture {{ pigment {{ color {} }} finish {{ ambient 0.22 diffuse 0.7 "
                 "specular 0.2 roughness 0.03 }} }}\n"
                 "#declare T_large = texture {{ pigment {{ color {} }} finish {{ ambient 0.10 diffuse 0.7 "
                 "specular 0.35 roughness 0.02 }} }}\n"
                 "#declare T_base = texture {{ pigment {{ color {} }} finish {{ ambient 0.2 diffuse 0.7 }} }}\n",
                 kSmallColour, kLargeColour, kBaseColour);

  // Grains: one union per species with a shared texture, so a scene of 2e5 spheres
  // stays cheap to parse and bound.
  for (int species = 0; species < 2; ++species) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < s.spheres.size(); ++i) {
      const auto& p = s.spheres[i];
      if ((s.kind[i] == 1 ? 1 : 0) != species || in_wedge(s, p[0], p[1])) continue;
      if (n++ == 0) o += "union {\n";
      fmt::format_to(out, "sphere{{<{:.4f},{:.4f},{:.4f}>,{:.4f}}}\n", p[0], p[1], p[2], 0.5 * p[3]);
    }
    if (n == 1) o += "sphere{<0,0,-1e6>,0}\n";  // a union needs two members
    if (n > 0) fmt::format_to(out, "texture {{ {} }} }}\n", species == 1 ? "T_large" : "T_small");
  }

  // The base, cut by the same wedge so its profile shows in the cut faces as a
  // solid sawtooth band (difference caps the cut tubes).
  const std::size_t nb = s.base_rings.size() + s.base_rods.size();
  if (nb > 0) {
    o += "difference {\nunion {\n";
    for (const auto& b : s.base_rings) {
      if (b[0] > 0.5 * b[2])
        fmt::format_to(out, "torus{{{:.5g},{:.5g} rotate 90*x translate <0,0,{:.5g}>}}\n", b[0], 0.5 * b[2],
                       b[1]);
      else  // a ring about as small as its tube: a sphere on the axis
        fmt::format_to(out, "sphere{{<0,0,{:.5g}>,{:.5g}}}\n", b[1], 0.5 * b[2] + b[0]);
    }
    for (const auto& b : s.base_rods)
      fmt::format_to(out, "cylinder{{<{:.5g},0,{:.5g}>,<{:.5g},{:.5g},{:.5g}>,{:.5g}}}\n", b[0], b[1], b[0],
                     s.depth, b[1], 0.5 * b[2]);
    if (nb == 1) o += "sphere{<0,0,-1e6>,0}\n";
    o += "}\n";
    if (wedge_half(s) > 0.0) o += wedge_object(s) + "\n";
    else o += "sphere{<0,0,-1e6>,0}\n";
    o += "texture { T_base } }\n";
  }
  return o;
}

namespace {

// Runs POV-Ray in `dir` (its default I/O security lets it read and write only the
// current directory and /tmp) with stdout and stderr into `log`; throws OutputError
// for `png` when it cannot start, fails or runs past the time limit.
void run_povray(const fs::path& dir, const std::string& pov, const std::string& out_png, int w, int h,
                const std::string& log, const fs::path& png) {
  const char* env = std::getenv("GRANSEG_POVRAY");
  const std::string exe = env && *env ? env : "/usr/bin/povray";
  if (::access(exe.c_str(), X_OK) != 0)
    throw OutputError(fmt::format("{}: cannot render 3D: POV-Ray not found at {} (apt-get install povray)",
                                  png.string(), exe));
  std::vector<std::string> args{exe,        "+I" + pov, "+O" + out_png, fmt::format("+W{}", w),
                                fmt::format("+H{}", h), "-D",       "+A0.3",        "+FN",
                                "-P",       "-V"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string dir_s = dir.string();
  const int fd = ::open((dir / log).c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(fmt::format("{}: cannot write POV-Ray log in {}", png.string(), dir_s));
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec.
    if (::chdir(dir_s.c_str()) != 0) ::_exit(126);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fd);
  if (pid < 0) throw OutputError(fmt::format("{}: cannot start POV-Ray: fork failed", png.string()));
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kTimeoutSeconds);
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw OutputError(fmt::format("{}: lost the POV-Ray process", png.string()));
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      throw OutputError(fmt::format("{}: POV-Ray ran past {} s", png.string(), kTimeoutSeconds));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    // The last meaningful line of POV-Ray's output says what went wrong.
    std::ifstream in(dir / log);
    std::string line, last;
    while (std::getline(in, line))
      if (line.find_first_not_of(" \t\r") != std::string::npos && line.find("povray.conf") == std::string::npos)
        last = line;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    throw OutputError(fmt::format("{}: POV-Ray ({}) failed with status {}{}{} (apt-get install povray)", png.string(),
                                  exe, code, last.empty() ? "" : ": ", last));
  }
}

}  // namespace

void render_png_3d(const RenderScene3D& scene, const fs::path& png, int width_px) {
  const int height_px = render_height_3d(scene, width_px);
  const std::string pov_text = povray_scene_3d(scene, width_px, height_px);

  const fs::path dir = png.has_parent_path() ? png.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError(png.string() + ": cannot create directory: " + ec.message());
  static std::atomic<unsigned> counter{0};
  const std::string stem =
      fmt::format(".{}.tmp.{}.{}", png.filename().string(), ::getpid(), counter++);
  const std::string pov = stem + ".pov", raw = stem + ".raw.png", log = stem + ".log",
                    titled = stem + ".png";
  const bool keep_pov = std::getenv("GRANSEG_KEEP_POV") != nullptr;
  auto cleanup = [&] {
    std::error_code ignored;
    if (keep_pov) {
      fs::path kept = png;
      fs::rename(dir / pov, kept.replace_extension(".pov"), ignored);
    } else {
      fs::remove(dir / pov, ignored);
    }
    for (const auto& f : {raw, log, titled}) fs::remove(dir / f, ignored);
  };
  try {
    {
      std::ofstream f(dir / pov, std::ios::binary);
      f << pov_text;
      f.close();
      if (!f) throw OutputError(fmt::format("{}: cannot write {}", png.string(), (dir / pov).string()));
    }
    run_povray(dir, pov, raw, width_px, height_px, log, png);

    using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
    Surface img(cairo_image_surface_create_from_png((dir / raw).c_str()), &cairo_surface_destroy);
    if (cairo_surface_status(img.get()) != CAIRO_STATUS_SUCCESS ||
        cairo_image_surface_get_width(img.get()) != width_px ||
        cairo_image_surface_get_height(img.get()) != height_px)
      throw OutputError(fmt::format("{}: POV-Ray wrote no usable picture", png.string()));
    if (!scene.title.empty()) {
      cairo_t* cr = cairo_create(img.get());
      const double font = std::max(11.0, width_px / 70.0);
      cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
      cairo_set_font_size(cr, font);
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      cairo_move_to(cr, std::max(6.0, 0.012 * width_px), 1.2 * font);
      cairo_show_text(cr, scene.title.c_str());
      cairo_destroy(cr);
      cairo_surface_flush(img.get());
    }
    const cairo_status_t st = cairo_surface_write_to_png(img.get(), (dir / titled).c_str());
    if (st != CAIRO_STATUS_SUCCESS)
      throw OutputError(fmt::format("{}: cannot write PNG: {}", png.string(), cairo_status_to_string(st)));
    fs::rename(dir / titled, png, ec);
    if (ec) throw OutputError(fmt::format("{}: cannot write PNG: {}", png.string(), ec.message()));
  } catch (...) {
    cleanup();
    throw;
  }
  cleanup();
}

}  // namespace granseg
