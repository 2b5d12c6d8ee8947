#include "trussseg/sim/ray_caster.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "trussseg/core/coordinates.hpp"
#include "trussseg/core/environment_error.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/sim/return_model.hpp"

namespace trussseg {
namespace {

// One device for the process: creating a device spins up Embree's thread pool and costs
// milliseconds, far more than building a small scene.
const char* rtc_error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error";
}

// A device that does not start is the machine's problem (an unsupported CPU, a bad Embree
// configuration file such as ./.embree3 or ~/.embree3), not a bug: an EnvironmentError.
RTCDevice shared_device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) {
      const RTCError e = rtcGetDeviceError(nullptr);
      throw EnvironmentError(std::string("Embree: cannot start the ray-casting device (") + rtc_error_name(e) + ", code " +
                             std::to_string(int(e)) + "); check the CPU and any .embree3 configuration file");
    }
    return d;
  }();
  return device;
}

void check_device(const char* what) {
  const RTCError e = rtcGetDeviceError(shared_device());
  if (e == RTC_ERROR_NONE) return;
  if (e == RTC_ERROR_OUT_OF_MEMORY) throw std::bad_alloc();
  const std::string message = std::string("Embree: ") + what + " failed (" + rtc_error_name(e) + ", code " + std::to_string(int(e)) + ")";
  if (e == RTC_ERROR_UNSUPPORTED_CPU) throw EnvironmentError(message);
  throw std::runtime_error(message);  // a call the program got wrong: a bug
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Box-Muller on one 64-bit hash: both outputs of a pair come from the same hash, so a scan draws
// one hash and one log per two rays.
// Single precision is ample for noise of a few millimetres and keeps the noise to a fraction of
// the ray casting's cost.
void gaussian_pair(std::uint64_t seed, std::uint64_t pair, float& g0, float& g1) {
  const std::uint64_t h = splitmix64(seed ^ splitmix64(pair));
  // u1 in (0, 1] so that log(u1) is finite (24 bits: exact in a float); u2 in [0, 1).
  const float u1 = (static_cast<float>(h >> 40) + 1.0f) * 0x1.0p-24f;
  const float u2 = static_cast<float>((h >> 8) & 0xFFFFFFull) * 0x1.0p-24f;
  const float r = std::sqrt(-2.0f * std::log(u1));
  const float a = 2.0f * std::numbers::pi_v<float> * u2;
  g0 = r * std::cos(a);
  g1 = r * std::sin(a);
}

}  // namespace

float gaussian_from_counter(std::uint64_t seed, std::uint64_t counter) {
  float g0, g1;
  gaussian_pair(seed, counter >> 1, g0, g1);
  return (counter & 1) ? g1 : g0;
}

std::size_t Scan::returns() const {
  std::size_t n = 0;
  for (const auto& p : points) n += p.allFinite() ? 1 : 0;
  return n;
}

struct RayCaster::Impl {
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

RayCaster::RayCaster(const TriangleMesh& mesh, BvhQuality quality) : impl_(std::make_unique<Impl>()) {
  if (mesh.labels.size() != mesh.triangles.size())
    throw InputError("mesh: " + std::to_string(mesh.labels.size()) + " labels for " + std::to_string(mesh.triangles.size()) + " triangles");
  const auto nv = static_cast<long long>(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    if (t.minCoeff() < 0 || t.maxCoeff() >= nv) throw InputError("mesh: triangle index out of range");
  for (const auto& v : mesh.vertices) require_position_in_range(v, "mesh: vertex");
  if (!mesh.materials.empty() && mesh.materials.size() != mesh.triangles.size())
    throw InputError("mesh: " + std::to_string(mesh.materials.size()) + " materials for " + std::to_string(mesh.triangles.size()) + " triangles");
  labels_ = mesh.labels;
  vertices_ = mesh.vertices;
  triangles_ = mesh.triangles;
  materials_.resize(mesh.triangles.size());
  for (std::size_t i = 0; i < materials_.size(); ++i) materials_[i] = mesh.material(i);

  const RTCBuildQuality q = quality == BvhQuality::Low ? RTC_BUILD_QUALITY_LOW
                            : quality == BvhQuality::High ? RTC_BUILD_QUALITY_HIGH
                                                          : RTC_BUILD_QUALITY_MEDIUM;
  RTCDevice device = shared_device();
  impl_->scene = rtcNewScene(device);
  check_device("rtcNewScene");
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(impl_->scene, q);
  if (!mesh.triangles.empty()) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, q);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), mesh.vertices.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), mesh.triangles.size()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      check_device("rtcSetNewGeometryBuffer");
      throw std::bad_alloc();
    }
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) std::memcpy(vb + 3 * i, mesh.vertices[i].data(), 3 * sizeof(float));
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
  check_device("building the BVH");
}

// Moller-Trumbore against one triangle; +inf when the ray misses it.
float RayCaster::intersect_triangle(std::uint32_t prim, const Eigen::Vector3f& org, const Eigen::Vector3f& dir) const {
  const Eigen::Vector3i& tri = triangles_[prim];
  const Eigen::Vector3f& a = vertices_[tri[0]];
  const Eigen::Vector3f e1 = vertices_[tri[1]] - a, e2 = vertices_[tri[2]] - a;
  const Eigen::Vector3f p = dir.cross(e2);
  const float det = e1.dot(p);
  const float inf = std::numeric_limits<float>::infinity();
  if (std::abs(det) < 1e-12f) return inf;
  const float inv = 1.0f / det;
  const Eigen::Vector3f s = org - a;
  const float u = s.dot(p) * inv;
  if (u < 0.0f || u > 1.0f) return inf;
  const Eigen::Vector3f q = s.cross(e1);
  const float v = dir.dot(q) * inv;
  if (v < 0.0f || u + v > 1.0f) return inf;
  const float t = e2.dot(q) * inv;
  return t > 0.0f ? t : inf;
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

RayHit RayCaster::cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_min, float t_max) const {
  require_position_in_range(origin, "ray origin");
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = origin.x();
  rh.ray.org_y = origin.y();
  rh.ray.org_z = origin.z();
  rh.ray.dir_x = direction.x();
  rh.ray.dir_y = direction.y();
  rh.ray.dir_z = direction.z();
  rh.ray.tnear = t_min;
  rh.ray.tfar = t_max;
  rh.ray.mask = 0xFFFFFFFFu;  // Debian's Embree is built with ray masks: a zero mask hits nothing
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  RayHit out;
  if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
    out.distance = rh.ray.tfar;
    out.triangle = rh.hit.primID;
  }
  return out;
}

namespace {

// The trigonometry of a scan's ray directions, per column (azimuth) and per row (elevation).
struct RayTables {
  std::vector<float> cos_az, sin_az, cos_el, sin_el;
  void fill(const SensorModel& sensor) {
    constexpr float kDeg = std::numbers::pi_v<float> / 180.0f;
    const int h = sensor.channels(), w = sensor.horizontal_steps;
    cos_az.resize(w), sin_az.resize(w), cos_el.resize(h), sin_el.resize(h);
    for (int c = 0; c < w; ++c) {
      const float az = sensor.azimuth_deg(c) * kDeg;
      cos_az[c] = std::cos(az), sin_az[c] = std::sin(az);
    }
    for (int r = 0; r < h; ++r) {
      const float el = sensor.vertical_angles_deg[r] * kDeg;
      cos_el[r] = std::cos(el), sin_el[r] = std::sin(el);
    }
  }
  /// The unit direction of ray (r, c) in the sensor frame.
  Eigen::Vector3f local(int r, int c) const { return {cos_el[r] * cos_az[c], cos_el[r] * sin_az[c], sin_el[r]}; }
};

// One lane of a packet: the ray of (row, col), or a hole (row < 0) that the packet leaves empty.
struct Lane {
  std::int32_t row, col;
};

// The lanes of packets of 16 that cover an h x w range image in tiles of `rows` x (16 / rows).
// With `holes`, a tile cut by the image's border keeps its shape (its missing rays are empty lanes);
// without, the rays follow each other in tile order and a packet may span two tiles. (The two
// scans keep the packing each had: a ray's result may depend on the packet it travels in.)
// Built once per shape: each scan of a dataset has the shape of the one before.
struct TileLanes {
  int h = -1, w = -1, rows = -1;
  bool holes = false;
  std::vector<Lane> lanes;

  const std::vector<Lane>& of(int h_, int w_, int rows_, bool holes_) {
    if (h_ == h && w_ == w && rows_ == rows && holes_ == holes) return lanes;
    h = h_, w = w_, rows = rows_, holes = holes_;
    const int cols = 16 / rows;
    lanes.clear();
    for (int r0 = 0; r0 < h; r0 += rows)
      for (int c0 = 0; c0 < w; c0 += cols)
        for (int k = 0; k < 16; ++k) {
          const int r = r0 + k / cols, c = c0 + k % cols;
          if (r < h && c < w) lanes.push_back({r, c});
          else if (holes) lanes.push_back({-1, -1});
        }
    return lanes;
  }
};

// Casts rays in packets of 16, the one place that sets up Embree's packets. `make(i, org, dir)`
// fills ray i's origin and direction (scene frame) and returns false for an empty lane;
// `done(i, rh, k)` reads ray i's result from lane k of the packet (geomID RTC_INVALID_GEOMETRY_ID:
// a miss). Empty lanes are never passed to `done`.
template <typename Make, typename Done>
void cast_packets(RTCScene scene, std::size_t n, float t_far, Make&& make, Done&& done) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // neighbouring rays of a tile traverse alike
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  Eigen::Vector3f org, dir;
  for (std::size_t b = 0; b < n; b += 16) {
    for (int k = 0; k < 16; ++k) {
      const bool in = b + k < n && make(b + k, org, dir);
      valid[k] = in ? -1 : 0;
      if (!in) org.setZero(), dir = Eigen::Vector3f::UnitX();
      rh.ray.org_x[k] = org.x();
      rh.ray.org_y[k] = org.y();
      rh.ray.org_z[k] = org.z();
      rh.ray.dir_x[k] = dir.x();
      rh.ray.dir_y[k] = dir.y();
      rh.ray.dir_z[k] = dir.z();
      rh.ray.tnear[k] = 0.0f;
      rh.ray.tfar[k] = t_far;
      rh.ray.time[k] = 0.0f;
      rh.ray.mask[k] = 0xFFFFFFFFu;  // see RayCaster::cast()
      rh.ray.id[k] = static_cast<unsigned>(k);
      rh.ray.flags[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, scene, &context, &rh);
    for (int k = 0; k < 16 && b + k < n; ++k)
      if (valid[k]) done(b + k, rh, k);
  }
}

}  // namespace

void RayCaster::scan(const SensorModel& sensor, const Eigen::Isometry3f& pose, std::uint64_t noise_seed, Scan& out) const {
  validate_sensor_model(sensor, "sensor '" + sensor.name + "'");
  // Every scan of every tool comes here: the one check of the pose before a ray is cast.
  require_position_in_range(pose.translation(), "sensor position");
  if (sensor.realistic()) {
    scan_realistic(sensor, pose, noise_seed, out);
    return;
  }
  out.intensity.clear();
  const int h = sensor.channels();
  const int w = sensor.horizontal_steps;
  out.width = static_cast<std::uint32_t>(w);
  out.height = static_cast<std::uint32_t>(h);
  out.points.resize(std::size_t(w) * h);
  out.labels.resize(std::size_t(w) * h);

  thread_local RayTables tables;
  tables.fill(sensor);
  const Eigen::Matrix3f R = pose.linear();
  const Eigen::Vector3f o = pose.translation();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float sigma = sensor.range_noise_sigma;
  float pair[2] = {0, 0};
  std::size_t pair_of = ~std::size_t(0);

  // Packets are tiles of the range image, rows x (16 / rows), shaped to span the smallest angle
  // for this sensor's channel and azimuth spacing: the tighter a packet's cone of directions, the
  // more of the BVH its rays share (4 x 4 on an OS1-128 casts 30 % faster than 1 x 16).
  const float dv = h > 1 ? (sensor.vertical_angles_deg.front() - sensor.vertical_angles_deg.back()) / float(h - 1) : 0.0f;
  const float dh = sensor.horizontal_fov_deg / float(w);
  int tile_rows = 1;
  for (int rows = 2; rows <= 16 && rows <= h; rows *= 2)
    if (std::max(rows * dv, (16 / rows) * dh) < std::max(tile_rows * dv, (16 / tile_rows) * dh)) tile_rows = rows;
  thread_local TileLanes tiles;
  const std::vector<Lane>& lanes = tiles.of(h, w, tile_rows, true);
  cast_packets(
      impl_->scene, lanes.size(), sensor.max_range,
      [&](std::size_t i, Eigen::Vector3f& org, Eigen::Vector3f& dir) {
        const Lane l = lanes[i];
        if (l.row < 0) return false;
        org = o;
        dir = R * tables.local(l.row, l.col);
        return true;
      },
      [&](std::size_t i, const RTCRayHit16& rh, int k) {
        const Lane l = lanes[i];
        const std::size_t idx = std::size_t(l.row) * w + l.col;
        const float t = rh.ray.tfar[k];
        if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID || t < sensor.min_range) {
          out.points[idx] = Eigen::Vector3f::Constant(nan);
          out.labels[idx] = 0;
          return;
        }
        float range = t;
        if (sigma > 0.0f) {
          // Both values of a Box-Muller pair serve rays 2m and 2m + 1 (= gaussian_from_counter).
          if (pair_of != (idx >> 1)) {
            pair_of = idx >> 1;
            gaussian_pair(noise_seed, pair_of, pair[0], pair[1]);
          }
          range += sigma * pair[idx & 1];
        }
        out.points[idx] = tables.local(l.row, l.col) * range;
        out.labels[idx] = labels_[rh.hit.primID[k]];
      });
}

namespace {

// A uniform in [0, 1) from a counter, on a stream of its own (the dropouts), independent of the noise.
float uniform_from_counter(std::uint64_t seed, std::uint64_t counter) {
  const std::uint64_t h = splitmix64((seed ^ 0xD1B54A32D192ED03ull) ^ splitmix64(counter ^ 0x8CB92BA72F3D8DD7ull));
  return static_cast<float>(h >> 40) * 0x1.0p-24f;
}

// What one ray of a realistic scan hit: range along its own direction, triangle, |cos incidence|.
struct RayResult {
  float t;
  std::uint32_t prim;
  float cos_in;
};

// Lane k of a packet as a RayResult; a miss comes back with prim = kNoHit.
inline RayResult ray_result(const RTCRayHit16& rh, int k) {
  if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) return {std::numeric_limits<float>::infinity(), RayHit::kNoHit, 0.0f};
  const Eigen::Vector3f ng(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]);
  const Eigen::Vector3f d(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
  const float nn = ng.norm() * d.norm();
  return {rh.ray.tfar[k], rh.hit.primID[k], nn > 0 ? std::abs(ng.dot(d)) / nn : 0.0f};
}

}  // namespace

void RayCaster::scan_realistic(const SensorModel& sensor, const Eigen::Isometry3f& pose, std::uint64_t noise_seed,
                               Scan& out) const {
  constexpr float kDeg = std::numbers::pi_v<float> / 180.0f;
  const int h = sensor.channels();
  const int w = sensor.horizontal_steps;
  const std::size_t n = std::size_t(w) * h;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float exponent = sensor.reflectivity.incidence_exponent;
  const BeamFootprint& fp = sensor.footprint;
  const std::vector<SubRay> pattern = footprint_pattern(fp);
  const int ring = static_cast<int>(pattern.size()) - 1;

  // Ray frames in the sensor frame: direction d and its tangents u (azimuth increasing) and v
  // (elevation increasing) per row and column.
  thread_local RayTables tables;
  tables.fill(sensor);
  const std::vector<float>&cos_az = tables.cos_az, &sin_az = tables.sin_az, &cos_el = tables.cos_el, &sin_el = tables.sin_el;
  auto local_dir = [&](int r, int c) { return tables.local(r, c); };

  // Each column's pose: the scan's pose, moved along the sweep's motion to the column's firing time.
  thread_local std::vector<Eigen::Matrix3f> col_R;
  thread_local std::vector<Eigen::Vector3f> col_o;
  const bool moving = sensor.motion.enabled();
  if (moving) {
    col_R.resize(w), col_o.resize(w);
    const Eigen::Vector3f omega = sensor.motion.angular_velocity_deg * kDeg;
    for (int c = 0; c < w; ++c) {
      const float t = ((float(c) + 0.5f) / float(w) - 0.5f) * sensor.motion.period;
      const float angle = omega.norm() * t;
      const Eigen::Matrix3f dR = angle > 0 ? Eigen::AngleAxisf(angle, omega.normalized()).toRotationMatrix()
                                           : Eigen::Matrix3f::Identity();
      col_R[c] = pose.linear() * dR;
      col_o[c] = pose.translation() + pose.linear() * (sensor.motion.linear_velocity * t);
    }
  }
  const Eigen::Matrix3f R0 = pose.linear();
  const Eigen::Vector3f o0 = pose.translation();
  auto R_of = [&](int c) -> const Eigen::Matrix3f& { return moving ? col_R[c] : R0; };
  auto o_of = [&](int c) -> const Eigen::Vector3f& { return moving ? col_o[c] : o0; };

  // Pass 1: the centre rays, in 4 x 4 tiles (2 x 8 or 1 x 16 on sensors of fewer channels).
  thread_local std::vector<RayResult> centre;
  thread_local TileLanes tiles;
  centre.resize(n);
  const std::vector<Lane>& lanes = tiles.of(h, w, h >= 4 ? 4 : h >= 2 ? 2 : 1, false);
  cast_packets(
      impl_->scene, n, sensor.max_range,
      [&](std::size_t i, Eigen::Vector3f& org, Eigen::Vector3f& dir) {
        const Lane l = lanes[i];
        org = o_of(l.col);
        dir = R_of(l.col) * local_dir(l.row, l.col);
        return true;
      },
      [&](std::size_t i, const RTCRayHit16& rh, int k) {
        centre[std::size_t(lanes[i].row) * w + lanes[i].col] = ray_result(rh, k);
      });

  // Pass 2: which beams straddle a depth discontinuity within their footprint, and on which side.
  // A beam's footprint spans about alpha = footprint_radius(t) / t around its centre; a surface edge
  // inside it crosses the beam's row or column within sqrt(2) alpha, so the neighbours up to that
  // angle along the row and the column show it: a neighbour that hits where this beam misses (or the
  // reverse), or whose range leaves this beam's surface by more than surface_gap. Only the ring
  // sub-rays pointing towards such a side are cast; the others, like every sub-ray of a beam with no
  // discontinuity near, are taken to hit the centre ray's surface. (An object thinner than the ray
  // spacing that no centre ray hits is missed, as in the clean model.)
  enum Side : std::uint8_t { kUp = 1, kDown = 2, kLeft = 4, kRight = 8 };  // up = row - 1, left = column - 1 (+u)
  thread_local std::vector<std::uint32_t> edge_beams;
  thread_local std::vector<std::uint8_t> edge_sides;
  edge_beams.clear();
  edge_sides.clear();
  // Which sides each ring sub-ray looks towards: +u is the azimuth-increasing side (column - 1).
  std::vector<std::uint8_t> ray_sides(pattern.size(), 0);
  for (int k = 1; k <= ring; ++k) {
    const Eigen::Vector2f& e = pattern[k].offset;
    ray_sides[k] = std::uint8_t((e.x() > 0.3f ? kLeft : 0) | (e.x() < -0.3f ? kRight : 0) | (e.y() > 0.3f ? kUp : 0) |
                                (e.y() < -0.3f ? kDown : 0));
  }
  const float tan_half = std::tan(0.5f * fp.divergence_deg * kDeg);
  const float aperture = 0.5f * fp.exit_diameter;
  if (ring > 0) {
    const float dv = h > 1 ? (sensor.vertical_angles_deg.front() - sensor.vertical_angles_deg.back()) / float(h - 1) * kDeg : 1.0f;
    const float dh = sensor.horizontal_fov_deg / float(w) * kDeg;
    const bool wrap = sensor.horizontal_fov_deg >= 360.0f;
    auto hit = [&](std::size_t i) { return centre[i].prim != RayHit::kNoHit; };
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        const std::size_t i = std::size_t(r) * w + c;
        const bool hit_i = hit(i);
        float t = hit_i ? centre[i].t : inf;
        if (!hit_i) {  // a miss beside a hit may still catch its edge: size the footprint there
          if (r > 0 && hit(i - w)) t = std::min(t, centre[i - w].t);
          if (r + 1 < h && hit(i + w)) t = std::min(t, centre[i + w].t);
          if (c > 0 && hit(i - 1)) t = std::min(t, centre[i - 1].t);
          if (c + 1 < w && hit(i + 1)) t = std::min(t, centre[i + 1].t);
          if (wrap && c == 0 && hit(i + w - 1)) t = std::min(t, centre[i + w - 1].t);
          if (wrap && c == w - 1 && hit(i + 1 - w)) t = std::min(t, centre[i + 1 - w].t);
          if (!(t < inf)) continue;
        }
        const float alpha = 1.41421356f * (aperture / std::max(t, 1e-3f) + tan_half);
        const int kr = std::min(1024, int(std::ceil(alpha / dv))), kc = std::min(1024, int(std::ceil(alpha / dh)));
        // On this beam's surface plane, a neighbour at angle a away sees a range within about
        // t tan(incidence) a of t (first order; 5 % slack for the second): farther off is an edge.
        const float cos_i = hit_i ? std::max(centre[i].cos_in, 1e-3f) : 1.0f;
        const float slope = hit_i ? 1.05f * t * std::sqrt(std::max(0.0f, 1.0f - cos_i * cos_i)) / cos_i : 0.0f;
        // The lambdas of this loop are forced inline: called about four times per beam, GCC kept
        // differs() out of line, and its calls cost more than its work.
        auto differs = [&](int rq, int cq, float angle) __attribute__((always_inline)) -> int {
          if (rq < 0 || rq >= h) return 0;
          if (cq < 0 || cq >= w) {
            if (!wrap) return 0;
            cq = ((cq % w) + w) % w;  // kc may exceed w on a sensor with few columns
          }
          const std::size_t q = std::size_t(rq) * w + cq;
          // 1: this beam's surface is in front (the neighbour misses or lies behind), 2: the other way.
          if (hit(q) != hit_i) return hit_i ? 1 : 2;
          if (!hit_i || std::abs(centre[q].t - t) <= slope * angle + fp.surface_gap) return 0;
          return centre[q].t > t ? 1 : 2;
        };
        auto row_angle = [&](int rq) __attribute__((always_inline)) {
          return rq < 0 || rq >= h ? 0.0f : std::abs(sensor.vertical_angles_deg[rq] - sensor.vertical_angles_deg[r]) * kDeg;
        };
        // Per side: the first neighbour that differs, and whether this beam's surface is in front of it.
        std::uint8_t sides = 0, front = 0;
        auto mark = [&](int type, std::uint8_t side) __attribute__((always_inline)) {
          if (!type) return false;
          sides |= side;
          front |= type == 1 ? side : 0;
          return true;
        };
        for (int k = 1; k <= kr; ++k)
          if (mark(differs(r - k, c, row_angle(r - k)), kUp)) break;
        for (int k = 1; k <= kr; ++k)
          if (mark(differs(r + k, c, row_angle(r + k)), kDown)) break;
        for (int k = 1; k <= kc; ++k)
          if (mark(differs(r, c - k, float(k) * dh * cos_el[r]), kLeft)) break;
        for (int k = 1; k <= kc; ++k)
          if (mark(differs(r, c + k, float(k) * dh * cos_el[r]), kRight)) break;
        if (sides) {
          edge_beams.push_back(std::uint32_t(i));
          edge_sides.push_back(std::uint8_t(sides | (front << 4)));
        }
      }
    }
  }

  // Pass 3: the ring sub-rays towards the discontinuities. sub_of[e * ring + k - 1] indexes the
  // result of ring ray k of edge beam e, or is -1 where that ray is taken to hit the centre's surface.
  // A ray towards sides where this beam's surface is in front needs no cast if it still hits the
  // centre ray's own triangle: nothing nearer can cover it there unless the neighbours missed it too.
  thread_local std::vector<std::int32_t> sub_of;
  thread_local std::vector<RayResult> sub;
  thread_local std::vector<std::uint32_t> to_cast;
  thread_local std::vector<Eigen::Vector3f> sub_org, sub_dir;
  sub_of.assign(edge_beams.size() * std::size_t(ring), -1);
  sub.clear();
  to_cast.clear();
  sub_org.clear();
  sub_dir.clear();
  // u, v and d are orthonormal, so |d + tan_half lateral| = sqrt(1 + tan_half^2) for a unit lateral.
  const float unit = 1.0f / std::sqrt(1.0f + tan_half * tan_half);
  for (std::size_t e = 0; e < edge_beams.size(); ++e) {
    const std::uint32_t i = edge_beams[e];
    const int r = int(i / w), c = int(i % w);
    const std::uint8_t sides = edge_sides[e] & 15, front = edge_sides[e] >> 4;
    for (int k = 1; k <= ring; ++k) {
      const std::uint8_t towards = ray_sides[k] & sides;
      if (!towards) continue;
      const Eigen::Vector2f& off = pattern[k].offset;
      const Eigen::Vector3f lateral(-off.x() * sin_az[c] - off.y() * sin_el[r] * cos_az[c],
                                    off.x() * cos_az[c] - off.y() * sin_el[r] * sin_az[c], off.y() * cos_el[r]);
      const Eigen::Vector3f org = o_of(c) + R_of(c) * (aperture * lateral);
      const Eigen::Vector3f dir = R_of(c) * ((local_dir(r, c) + tan_half * lateral) * unit);
      sub_of[e * ring + k - 1] = std::int32_t(sub.size());
      RayResult own{inf, RayHit::kNoHit, 0.0f};
      if ((towards & ~front) == 0 && centre[i].prim != RayHit::kNoHit) {
        const std::uint32_t prim = centre[i].prim;
        const float t_own = intersect_triangle(prim, org, dir);
        if (t_own <= sensor.max_range) own = {t_own, prim, centre[i].cos_in};
      }
      sub.push_back(own);
      if (own.prim == RayHit::kNoHit) {
        to_cast.push_back(std::uint32_t(sub.size() - 1));
        sub_org.push_back(org);
        sub_dir.push_back(dir);
      }
    }
  }
  if (!to_cast.empty()) {
    cast_packets(
        impl_->scene, to_cast.size(), sensor.max_range,
        [&](std::size_t j, Eigen::Vector3f& org, Eigen::Vector3f& dir) {
          org = sub_org[j];
          dir = sub_dir[j];
          return true;
        },
        [&](std::size_t j, const RTCRayHit16& rh, int k) { sub[to_cast[j]] = ray_result(rh, k); });
  }

  // Pass 4: each beam's return: the footprint rule, then dropouts, noise and intensity.
  out.width = static_cast<std::uint32_t>(w);
  out.height = static_cast<std::uint32_t>(h);
  out.points.resize(n);
  out.labels.resize(n);
  out.intensity.assign(sensor.intensity.enabled ? n : 0, 0.0f);
  thread_local std::vector<SubRayHit> hits;
  std::size_t next_edge = 0;
  float pair[2] = {0, 0};
  std::size_t pair_of = ~std::size_t(0);
  auto hit_of = [&](const RayResult& res, float weight) {
    return SubRayHit{res.t, return_signal(weight, sensor.reflectivity_of(materials_[res.prim]), res.cos_in, exponent, res.t),
                     labels_[res.prim]};
  };
  // Above this signal the curve gives p > 1 - 1e-4 (exp(-9.2) = 1e-4): taken as 1, saving an exp
  // for most returns.
  const float sure_signal = [&] {
    const Dropouts& d = sensor.dropouts;
    const float x50 = 1.0f + 0.5f * d.width;
    const float scale = 0.5f * d.width / std::log(d.reference_probability / (1.0f - d.reference_probability));
    const float x = x50 - 9.2f * scale;
    return x > 0.0f ? d.reference_reflectivity / (x * x * d.reference_range * d.reference_range) : inf;
  }();
  for (int r = 0; r < h; ++r)
  for (int c = 0; c < w; ++c) {
    const std::size_t i = std::size_t(r) * w + c;
    BeamReturn ret;
    const bool centre_hit = centre[i].prim != RayHit::kNoHit;
    if (next_edge < edge_beams.size() && edge_beams[next_edge] == i) {
      hits.clear();
      if (centre_hit) hits.push_back(hit_of(centre[i], pattern[0].weight));
      for (int k = 1; k <= ring; ++k) {
        const std::int32_t j = sub_of[next_edge * ring + k - 1];
        if (j >= 0 ? sub[j].prim != RayHit::kNoHit : centre_hit) hits.push_back(hit_of(j >= 0 ? sub[j] : centre[i], pattern[k].weight));
      }
      ++next_edge;
      ret = resolve_footprint(fp, hits);
    } else if (centre_hit) {
      const SubRayHit one = hit_of(centre[i], 1.0f);
      ret = {true, one.range, one.signal, one.label, 1, false};
    }
    bool keep = ret.valid && ret.range >= sensor.min_range && ret.range <= sensor.max_range;
    if (keep && sensor.dropouts.enabled) {
      const float p = (1.0f - sensor.dropouts.random_loss) *
                      (ret.signal > sure_signal ? 1.0f : detection_probability(sensor.dropouts, ret.signal));
      keep = uniform_from_counter(noise_seed, i) < p;
    }
    if (!keep) {
      out.points[i] = Eigen::Vector3f::Constant(nan);
      out.labels[i] = 0;
      continue;
    }
    float range = ret.range;
    const float sigma = range_sigma(sensor, range, ret.signal);
    if (sigma > 0.0f) {
      if (pair_of != (i >> 1)) {
        pair_of = i >> 1;
        gaussian_pair(noise_seed, pair_of, pair[0], pair[1]);
      }
      range += sigma * pair[i & 1];
    }
    out.points[i] = local_dir(r, c) * range;
    out.labels[i] = ret.label;
    if (sensor.intensity.enabled) out.intensity[i] = sensor.intensity.scale * ret.signal;
  }
}

}  // namespace trussseg
