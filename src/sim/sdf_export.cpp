#include <Eigen/Geometry>
#include <sstream>

#include "trussseg/core/error.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/sim/sdf.hpp"

namespace trussseg {

namespace {

struct Part {
  std::string name;
  Eigen::Vector3d centre;
  Eigen::Matrix3d rotation;  // columns: the geometry's x, y, z axes in the model frame
  bool cylinder;
  Eigen::Vector3d size;      // box: x y z; cylinder: radius, length, unused
};

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&apos;"; break;
      default: o += c;
    }
  }
  return o;
}

void pose(std::ostream& out, const Part& p) {
  // SDFormat's rpy: R = Rz(yaw) Ry(pitch) Rx(roll), the order Eigen's eulerAngles(2, 1, 0) returns.
  const Eigen::Vector3d ypr = p.rotation.eulerAngles(2, 1, 0);
  out << "<pose>" << p.centre.x() << ' ' << p.centre.y() << ' ' << p.centre.z() << ' ' << ypr[2] << ' ' << ypr[1]
      << ' ' << ypr[0] << "</pose>";
}

void geometry(std::ostream& out, const Part& p) {
  if (p.cylinder)
    out << "<geometry><cylinder><radius>" << p.size[0] << "</radius><length>" << p.size[1]
        << "</length></cylinder></geometry>";
  else
    out << "<geometry><box><size>" << p.size[0] << ' ' << p.size[1] << ' ' << p.size[2] << "</size></box></geometry>";
}

std::vector<Part> parts_of(const Bar& b, std::size_t index) {
  const Eigen::Vector3d a = b.a.cast<double>(), e = b.b.cast<double>();
  const Eigen::Vector3d d = (e - a).normalized(), u = b.side.cast<double>(), v = d.cross(u);
  const double len = (e - a).norm(), w = b.section.width, t = b.section.thickness;
  const Eigen::Vector3d c = 0.5 * (a + e);
  const std::string name = "bar_" + std::to_string(index);
  Eigen::Matrix3d along;  // x along the bar, y along the side
  along << d, u, v;
  switch (b.section.profile) {
    case BarProfile::Box:
      return {{name, c, along, false, {len, w, w}}};
    case BarProfile::Tube: {
      Eigen::Matrix3d r;
      r << u, v, d;
      return {{name, c, r, true, {0.5 * w, len, 0}}};
    }
    case BarProfile::Angle: {
      // The L of bar.cpp: leg 0 spans the whole width along `u` at v in [-w/2, -w/2 + t]; leg 1
      // spans v in [-w/2 + t, w/2] at u in [-w/2, -w/2 + t].
      const double h = 0.5 * w;
      return {{name + "_leg0", c + (-h + 0.5 * t) * v, along, false, {len, w, t}},
              {name + "_leg1", c + (-h + 0.5 * t) * u + 0.5 * t * v, along, false, {len, t, w - t}}};
    }
    case BarProfile::IBeam:
    case BarProfile::Channel: {
      // The outlines of bar.cpp: flanges across the whole width along `u` at v = +-(w/2 - t/2); the
      // I-beam's web on the axis, the channel's at u in [-w/2, -w/2 + t].
      const double h = 0.5 * w;
      const double web_u = b.section.profile == BarProfile::IBeam ? 0.0 : -h + 0.5 * t;
      return {{name + "_flange0", c + (-h + 0.5 * t) * v, along, false, {len, w, t}},
              {name + "_flange1", c + (h - 0.5 * t) * v, along, false, {len, w, t}},
              {name + "_web", c + web_u * u, along, false, {len, t, w - 2 * t}}};
    }
  }
  return {};
}

}  // namespace

std::string truss_sdf(const Truss& truss, const std::string& model_name) {
  std::ostringstream out;
  out.precision(9);
  out << "<?xml version=\"1.0\"?>\n<sdf version=\"1.7\">\n  <model name=\"" << xml_escape(model_name) << "\">\n"
      << "    <static>true</static>\n    <link name=\"structure\">\n";
  for (std::size_t i = 0; i < truss.bars.size(); ++i)
    for (const Part& p : parts_of(truss.bars[i], i)) {
      for (const char* kind : {"collision", "visual"}) {
        out << "      <" << kind << " name=\"" << p.name << "\">";
        pose(out, p);
        geometry(out, p);
        out << "</" << kind << ">\n";
      }
    }
  out << "    </link>\n  </model>\n</sdf>\n";
  return out.str();
}

void write_truss_sdf(const Truss& truss, const std::filesystem::path& path, const std::string& model_name) {
  const std::string text = truss_sdf(truss, model_name);
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace trussseg
