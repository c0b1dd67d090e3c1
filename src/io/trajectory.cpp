#include "panflow/io/trajectory.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

#include "panflow/core/error.hpp"
#include "panflow/core/markup.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/sim/kinematics.hpp"

namespace panflow::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormatNames[] = {"extxyz", "lammps", "vtk"};

// Shortest round-trip text (the CSV rule): exported values read back bit for bit.
void appendReal(std::string& out, double v) {
  out += formatCsvNumber(v);
}

void appendVec(std::string& out, const Vec3& v, char sep = ' ') {
  appendReal(out, v.x());
  out += sep;
  appendReal(out, v.y());
  out += sep;
  appendReal(out, v.z());
}

// Text for a double-quoted value: no quotes or line breaks inside.
std::string quotable(std::string text) {
  for (char& c : text)
    if (c == '"' || c == '\n' || c == '\r') c = '\'';
  return text;
}

std::string frameNumber(std::size_t index) {
  std::string s = std::to_string(index);
  return std::string(s.size() < 6 ? 6 - s.size() : 0, '0') + s;
}

sim::PanPose poseAt(const sim::PanParams& pan, double drive_time) {
  sim::PanParams p = pan;
  p.drive_start = 0;  // the frame's drive time is the time on this clock
  return sim::PanKinematics(p).pose(drive_time);
}

void checkFrame(const sim::Frame& f, const TrajectoryInfo& info, const fs::path& path) {
  if (f.position.size() != info.particles || f.velocity.size() != info.particles ||
      f.spin.size() != info.particles)
    throw Error("cannot write frame to " + path.string() + ": frame has " +
                std::to_string(f.position.size()) + " particles, the trajectory " +
                std::to_string(info.particles));
}

// ---- extended XYZ ---------------------------------------------------------

class ExtxyzWriter final : public TrajectoryWriter {
 public:
  ExtxyzWriter(const fs::path& dir, const std::string& stem, const TrajectoryInfo& info)
      : info_(info), path_(dir / (stem + ".extxyz")), file_(path_.string()) {}

  void write(const sim::Frame& f, std::size_t index) override {
    checkFrame(f, info_, path_);
    const sim::PanPose pose = poseAt(info_.pan, f.drive_time);
    line_.clear();
    line_ += std::to_string(info_.particles);
    line_ += "\nProperties=species:S:1:pos:R:3:velo:R:3:spin:R:3:radius:R:1:id:I:1 Time=";
    appendReal(line_, f.time);
    line_ += " drive_time=";
    appendReal(line_, f.drive_time);
    line_ += " pan_phase=";
    appendReal(line_, f.pan_phase);
    line_ += " pan_centre=\"";
    appendVec(line_, pose.centre);
    line_ += "\" pan_normal=\"";
    appendVec(line_, pose.normal);
    line_ += "\" frame=" + std::to_string(index) + " pbc=\"F F F\" units=\"m m/s rad/s s rad\"";
    line_ += " panflow=\"" + quotable(info_.provenance) + "\"\n";
    file_.write(line_);
    const double radius = info_.sigma / 2;
    for (std::size_t i = 0; i < info_.particles; ++i) {
      line_ = "X ";
      appendVec(line_, f.position[i]);
      line_ += ' ';
      appendVec(line_, f.velocity[i]);
      line_ += ' ';
      appendVec(line_, f.spin[i]);
      line_ += ' ';
      appendReal(line_, radius);
      line_ += ' ';
      line_ += std::to_string(i + 1);
      line_ += '\n';
      file_.write(line_);
    }
  }
  void commit() override { file_.commit(); }
  fs::path path() const override { return path_; }

 private:
  TrajectoryInfo info_;
  fs::path path_;
  AtomicFile file_;
  std::string line_;
};

// ---- LAMMPS dump ----------------------------------------------------------

class LammpsWriter final : public TrajectoryWriter {
 public:
  LammpsWriter(const fs::path& dir, const std::string& stem, const TrajectoryInfo& info)
      : info_(info), path_(dir / (stem + ".lammpstrj")), file_(path_.string()) {
    // A box that holds the pan in every pose: its reach sideways and up.
    const auto& pan = info_.pan;
    const double height = pan.lid_height + info_.sigma;
    const double reach = pan.radius + pan.orbit_radius + height * std::sin(pan.tilt) + info_.sigma;
    pan_lo_ =
        Vec3(-reach, -reach, -(pan.radius + pan.orbit_radius) * std::sin(pan.tilt) - info_.sigma);
    pan_hi_ = Vec3(reach, reach, height + (pan.radius + pan.orbit_radius) * std::sin(pan.tilt));
  }

  void write(const sim::Frame& f, std::size_t index) override {
    checkFrame(f, info_, path_);
    // Without a lid a particle may fly above the pan's box: grow the box to it.
    Vec3 lo = pan_lo_, hi = pan_hi_;
    const double r = info_.sigma / 2;
    for (const Vec3& x : f.position) {
      lo = lo.cwiseMin(x - Vec3::Constant(r));
      hi = hi.cwiseMax(x + Vec3::Constant(r));
    }
    // No "ITEM: TIME": LAMMPS before 2022 refuses dumps that have it; the
    // timestep is the frame's index, its times are in the .pfs.
    line_ = "ITEM: TIMESTEP\n" + std::to_string(index) + "\nITEM: NUMBER OF ATOMS\n" +
            std::to_string(info_.particles) + "\nITEM: BOX BOUNDS ff ff ff\n";
    for (int k = 0; k < 3; ++k) {
      appendReal(line_, lo[k]);
      line_ += ' ';
      appendReal(line_, hi[k]);
      line_ += '\n';
    }
    line_ += "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius\n";
    file_.write(line_);
    for (std::size_t i = 0; i < info_.particles; ++i) {
      line_ = std::to_string(i + 1) + " 1 ";
      appendVec(line_, f.position[i]);
      line_ += ' ';
      appendVec(line_, f.velocity[i]);
      line_ += ' ';
      appendVec(line_, f.spin[i]);
      line_ += ' ';
      appendReal(line_, r);
      line_ += '\n';
      file_.write(line_);
    }
  }
  void commit() override { file_.commit(); }
  fs::path path() const override { return path_; }

 private:
  TrajectoryInfo info_;
  fs::path path_;
  AtomicFile file_;
  Vec3 pan_lo_, pan_hi_;
  std::string line_;
};

// ---- VTK XML PolyData + .pvd ----------------------------------------------

void appendDataArray(std::string& out, const char* type, const char* name, int components,
                     const std::string& values) {
  out += "        <DataArray type=\"";
  out += type;
  out += "\" Name=\"";
  out += name;
  out += "\" NumberOfComponents=\"" + std::to_string(components) + "\" format=\"ascii\">\n";
  out += values;
  out += "\n        </DataArray>\n";
}

std::string vectorValues(const std::vector<Vec3>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) s += ' ';
    appendVec(s, v[i]);
  }
  return s;
}

// FieldData of a frame: its times, so a single .vtp says when it is.
std::string fieldData(const sim::Frame& f) {
  std::string s = "    <FieldData>\n";
  auto scalar = [&](const char* name, double v) {
    s += "      <DataArray type=\"Float64\" Name=\"";
    s += name;
    s += "\" NumberOfTuples=\"1\" format=\"ascii\">";
    appendReal(s, v);
    s += "</DataArray>\n";
  };
  scalar("TimeValue", f.time);
  scalar("drive_time", f.drive_time);
  scalar("pan_phase", f.pan_phase);
  return s + "    </FieldData>\n";
}

class VtkWriter final : public TrajectoryWriter {
 public:
  VtkWriter(const fs::path& dir, const std::string& stem, const TrajectoryInfo& info)
      : info_(info),
        path_(dir / (stem + ".pvd")),
        frames_dir_(dir / stem),
        temp_dir_(dir / (stem + ".tmp." + std::to_string(::getpid()))),
        pvd_(path_.string()) {
    std::error_code ec;
    fs::remove_all(temp_dir_, ec);
    if (!fs::create_directories(temp_dir_, ec) && ec)
      throw Error("cannot create " + temp_dir_.string() + ": " + ec.message());
    pvd_.write("<?xml version=\"1.0\"?>\n<!-- " + xmlComment(info_.provenance) +
               " -->\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
               "  <Collection>\n");
  }
  ~VtkWriter() override {
    if (!committed_) {
      std::error_code ec;
      fs::remove_all(temp_dir_, ec);
    }
  }

  void write(const sim::Frame& f, std::size_t index) override {
    checkFrame(f, info_, path_);
    const std::string number = frameNumber(index);
    const std::string particles = "particles_" + number + ".vtp", pan = "pan_" + number + ".vtp";
    writeFileAtomic((temp_dir_ / particles).string(), particleFile(f));
    writeFileAtomic((temp_dir_ / pan).string(), panFile(f));
    std::string entry;
    for (const auto& [part, name] : {std::pair{0, particles}, std::pair{1, pan}}) {
      entry += "    <DataSet timestep=\"";
      appendReal(entry, f.time);
      entry += "\" part=\"" + std::to_string(part) + "\" file=\"" +
               escapeMarkup((frames_dir_.filename() / name).string()) + "\"/>\n";
    }
    pvd_.write(entry);
  }

  void commit() override {
    pvd_.write("  </Collection>\n</VTKFile>\n");
    std::error_code ec;
    fs::remove_all(frames_dir_, ec);  // an older export under the same name
    fs::rename(temp_dir_, frames_dir_, ec);
    if (ec)
      throw Error("cannot rename " + temp_dir_.string() + " to " + frames_dir_.string() + ": " +
                  ec.message());
    committed_ = true;
    pvd_.commit();
  }
  fs::path path() const override { return path_; }

 private:
  static std::string xmlComment(std::string text) {
    for (std::size_t p; (p = text.find("--")) != std::string::npos;) text.replace(p, 2, "- -");
    return text;
  }

  std::string header(const std::string& provenance_comment) const {
    return "<?xml version=\"1.0\"?>\n<!-- " + provenance_comment +
           " -->\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <PolyData>\n";
  }

  std::string particleFile(const sim::Frame& f) const {
    const std::size_t n = info_.particles;
    std::string s = header(xmlComment(info_.provenance));
    s += fieldData(f);
    s += "    <Piece NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfVerts=\"" +
         std::to_string(n) + "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    s += "      <Points>\n";
    appendDataArray(s, "Float64", "Points", 3, vectorValues(f.position));
    s += "      </Points>\n      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
    appendDataArray(s, "Float64", "velocity", 3, vectorValues(f.velocity));
    appendDataArray(s, "Float64", "spin", 3, vectorValues(f.spin));
    std::string radius, id, connectivity, offsets;
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) {
        radius += ' ';
        id += ' ';
        connectivity += ' ';
        offsets += ' ';
      }
      appendReal(radius, info_.sigma / 2);
      id += std::to_string(i + 1);
      connectivity += std::to_string(i);
      offsets += std::to_string(i + 1);
    }
    appendDataArray(s, "Float64", "radius", 1, radius);
    appendDataArray(s, "Int64", "id", 1, id);
    s += "      </PointData>\n      <Verts>\n";
    appendDataArray(s, "Int64", "connectivity", 1, connectivity);
    appendDataArray(s, "Int64", "offsets", 1, offsets);
    s += "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    return s;
  }

  std::string panFile(const sim::Frame& f) const {
    const PanMesh mesh = panMesh(info_.pan, f.drive_time);
    std::string s = header(xmlComment(info_.provenance));
    s += fieldData(f);
    s += "    <Piece NumberOfPoints=\"" + std::to_string(mesh.points.size()) +
         "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" +
         std::to_string(mesh.polygons.size()) + "\">\n      <Points>\n";
    appendDataArray(s, "Float64", "Points", 3, vectorValues(mesh.points));
    s += "      </Points>\n      <CellData Scalars=\"part\">\n";
    std::string part, connectivity, offsets;
    std::size_t offset = 0;
    for (std::size_t k = 0; k < mesh.polygons.size(); ++k) {
      if (k > 0) {
        part += ' ';
        offsets += ' ';
      }
      part += std::to_string(mesh.part[k]);
      for (int point : mesh.polygons[k]) {
        if (!connectivity.empty()) connectivity += ' ';
        connectivity += std::to_string(point);
      }
      offset += mesh.polygons[k].size();
      offsets += std::to_string(offset);
    }
    appendDataArray(s, "Int32", "part", 1, part);
    s += "      </CellData>\n      <Polys>\n";
    appendDataArray(s, "Int64", "connectivity", 1, connectivity);
    appendDataArray(s, "Int64", "offsets", 1, offsets);
    s += "      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    return s;
  }

  TrajectoryInfo info_;
  fs::path path_, frames_dir_, temp_dir_;
  AtomicFile pvd_;
  bool committed_ = false;
};

long parseIndex(const std::string& part, const std::string& text, const std::string& what) {
  long v = 0;
  auto r = std::from_chars(part.data(), part.data() + part.size(), v);
  if (r.ec != std::errc() || r.ptr != part.data() + part.size())
    throw InputError(
        what + ": \"" + text + "\" is not a frame range: \"" + part +
        "\" is not an integer (expected START:STOP:STEP, each optional, e.g. 0:100:5 or ::10)");
  return v;
}

}  // namespace

std::optional<TrajectoryFormat> trajectoryFormatFromName(std::string_view name) {
  for (int i = 0; i < 3; ++i)
    if (name == kFormatNames[i]) return static_cast<TrajectoryFormat>(i);
  return std::nullopt;
}

const char* trajectoryFormatName(TrajectoryFormat format) {
  return kFormatNames[static_cast<int>(format)];
}

std::string trajectoryFormatNames() {
  return "extxyz, lammps, vtk";
}

std::unique_ptr<TrajectoryWriter> makeTrajectoryWriter(TrajectoryFormat format, const fs::path& dir,
                                                       const std::string& stem,
                                                       const TrajectoryInfo& info) {
  switch (format) {
    case TrajectoryFormat::Extxyz:
      return std::make_unique<ExtxyzWriter>(dir, stem, info);
    case TrajectoryFormat::Lammps:
      return std::make_unique<LammpsWriter>(dir, stem, info);
    case TrajectoryFormat::Vtk:
      return std::make_unique<VtkWriter>(dir, stem, info);
  }
  throw Error("unknown trajectory format");
}

PanMesh panMesh(const sim::PanParams& pan, double drive_time, int segments) {
  const sim::PanPose pose = poseAt(pan, drive_time);
  sim::PanParams p = pan;
  p.drive_start = 0;
  const sim::PanKinematics kin(p);
  PanMesh mesh;
  const double top = pan.lid_height;  // the wall's height also without a lid (docs/export.md)
  for (double h : {0.0, top})
    for (int k = 0; k < segments; ++k) {
      const double theta = 2 * kPi * k / segments;
      mesh.points.push_back(
          kin.toLab(pose, Vec3(pan.radius * std::cos(theta), pan.radius * std::sin(theta), h)));
    }
  std::vector<int> bottom(segments);
  for (int k = 0; k < segments; ++k) bottom[k] = k;
  mesh.polygons.push_back(bottom);
  mesh.part.push_back(0);
  for (int k = 0; k < segments; ++k) {
    const int next = (k + 1) % segments;
    mesh.polygons.push_back({k, next, segments + next, segments + k});
    mesh.part.push_back(1);
  }
  if (pan.has_lid) {
    std::vector<int> lid(segments);
    for (int k = 0; k < segments; ++k) lid[k] = segments + k;
    mesh.polygons.push_back(lid);
    mesh.part.push_back(2);
  }
  return mesh;
}

FrameRange parseFrameRange(const std::string& text, std::size_t count, const std::string& what) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t colon = text.find(':', start);
    parts.push_back(
        text.substr(start, colon == std::string::npos ? std::string::npos : colon - start));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() > 3)
    throw InputError(
        what + ": \"" + text +
        "\" is not a frame range (expected START:STOP:STEP, each optional, e.g. 0:100:5 or ::10)");
  const long n = static_cast<long>(count);
  auto bound = [&](std::size_t k, long fallback) {
    if (k >= parts.size() || parts[k].empty()) return fallback;
    long v = parseIndex(parts[k], text, what);
    if (v < 0) v += n;
    return std::clamp(v, 0L, n);
  };
  FrameRange r;
  if (parts.size() == 1 && !parts[0].empty()) {  // a single frame
    long v = parseIndex(parts[0], text, what);
    if (v < 0) v += n;
    if (v < 0 || v >= n)
      throw InputError(what + ": frame " + parts[0] + " out of range (the file has " +
                       std::to_string(count) + " frames: 0 to " + std::to_string(n - 1) + ")");
    r.start = static_cast<std::size_t>(v);
    r.stop = r.start + 1;
    return r;
  }
  r.start = static_cast<std::size_t>(bound(0, 0));
  r.stop = static_cast<std::size_t>(bound(1, n));
  if (parts.size() == 3 && !parts[2].empty()) {
    const long step = parseIndex(parts[2], text, what);
    if (step < 1)
      throw InputError(what + ": \"" + text + "\": STEP must be at least 1, not " + parts[2]);
    r.step = static_cast<std::size_t>(step);
  }
  if (r.size() == 0)
    throw InputError(what + ": \"" + text + "\" selects no frame (the file has " +
                     std::to_string(count) + " frames: 0 to " + std::to_string(n - 1) + ")");
  return r;
}

}  // namespace panflow::io
