#include "engine/vtk_series.hpp"

#ifdef OFFDYN_HAVE_VTK
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCompositeDataSet.h>
#include <vtkCubeSource.h>
#include <vtkCylinderSource.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkInformation.h>
#include <vtkIntArray.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkStringArray.h>
#include <vtkStructuredGrid.h>
#include <vtkXMLMultiBlockDataWriter.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include "engine/system.hpp"
#endif

namespace offdyn {

#ifndef OFFDYN_HAVE_VTK

bool VtkSeries::available() { return false; }

std::unique_ptr<VtkSeries> VtkSeries::open(const Model&, const std::filesystem::path&, std::string& err) {
  err = "this offdyn was built without VTK, so it cannot write the ParaView series (--vtk, output.vtk): install "
        "libvtk9-dev (scripts/install-deps.sh) and rebuild";
  return nullptr;
}

#else

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A body's surface in its own frame: points and polygons (or one vertex: a marker).
struct Template {
  int body = 0;
  std::vector<Vec3> points;
  std::vector<std::vector<vtkIdType>> polys;  // empty: a marker
};

Template make_template(int b, const BodyShape& s) {
  Template t;
  t.body = b;
  vtkSmartPointer<vtkPolyData> pd;
  bool cylinder = false;
  switch (s.kind) {
    case BodyShape::Kind::Box: {
      vtkNew<vtkCubeSource> c;
      c->SetXLength(s.size.x()), c->SetYLength(s.size.y()), c->SetZLength(s.size.z());
      c->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
      c->Update();
      pd = c->GetOutput();
      break;
    }
    case BodyShape::Kind::Cylinder: {
      vtkNew<vtkCylinderSource> c;
      c->SetRadius(0.5 * s.size.x()), c->SetHeight(s.size.y()), c->SetResolution(24), c->CappingOn();
      c->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
      c->Update();
      pd = c->GetOutput();
      cylinder = true;
      break;
    }
    case BodyShape::Kind::Sphere: {
      vtkNew<vtkSphereSource> c;
      c->SetRadius(0.5 * s.size.x()), c->SetThetaResolution(24), c->SetPhiResolution(12);
      c->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
      c->Update();
      pd = c->GetOutput();
      break;
    }
    case BodyShape::Kind::None:
      t.points.push_back(Vec3::Zero());
      return t;
  }
  for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i) {
    double p[3];
    pd->GetPoint(i, p);
    // vtkCylinderSource's axis is y; offdyn's cylinders lie along body z.
    t.points.push_back(cylinder ? Vec3(p[0], -p[2], p[1]) : Vec3(p[0], p[1], p[2]));
  }
  vtkCellArray* polys = pd->GetPolys();
  polys->InitTraversal();
  vtkNew<vtkIdList> ids;
  while (polys->GetNextCell(ids)) {
    std::vector<vtkIdType> c(ids->GetNumberOfIds());
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) c[k] = ids->GetId(k);
    t.polys.push_back(std::move(c));
  }
  return t;
}

vtkSmartPointer<vtkDoubleArray> array(const std::string& name, int components, vtkIdType n) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name.c_str());
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(n);
  return a;
}

vtkSmartPointer<vtkStringArray> names_array(const std::vector<std::string>& names) {
  auto a = vtkSmartPointer<vtkStringArray>::New();
  a->SetName("names");
  for (const auto& n : names) a->InsertNextValue(n);
  return a;
}

class Series : public VtkSeries {
 public:
  Series(const Model& model, fs::path out_dir) : model_(model), out_(std::move(out_dir)) {
    dt_ = model.vtk.dt > 0 ? model.vtk.dt : model.output_dt;
  }
  ~Series() override { close(); }

  void sample(double t, const System& sys) override {
    // A frame at the first sample at or after each multiple of dt; a
    // repeated time (a stage's end and the next one's start) only once.
    const double tol = 1e-9 * std::max(1.0, std::abs(t));
    if (!entries_.empty() && (t <= last_t_ + tol || t < next_ - tol)) return;
    const Workspace& ws = sys.workspace();
    const EvalContext ctx(t, ws.kin.data());
    std::vector<std::pair<int, ElementDrawing>> drawings;
    for (std::size_t e = 0; e < model_.forces.size(); ++e) {
      ElementDrawing d;
      if (model_.forces[e]->draw(ctx, ws.outputs.data() + model_.force_output_offset[e], d) && d.points.size() >= 2)
        drawings.push_back({int(e), std::move(d)});
    }
    if (entries_.empty()) start(ws, drawings);
    vtkNew<vtkMultiBlockDataSet> mb;
    auto add = [&](vtkDataObject* block, const char* name) {
      const unsigned i = mb->GetNumberOfBlocks();
      mb->SetBlock(i, block);
      mb->GetMetaData(i)->Set(vtkCompositeDataSet::NAME(), name);
    };
    if (!templates_.empty()) add(bodies(ws), "bodies");
    for (const char* group : {"lines", "ropes"}) {
      std::vector<const std::pair<int, ElementDrawing>*> in;
      for (const auto& d : drawings)
        if (d.second.group == group) in.push_back(&d);
      if (!in.empty()) add(polylines(in), group);
    }
    if (sea_) add(sea(t), "sea");
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06d.vtm", int(entries_.size()));
    vtkNew<vtkXMLMultiBlockDataWriter> w;
    w->SetFileName((out_ / "vtk" / name).c_str());
    w->SetInputData(mb);
    w->SetDataModeToAppended();
    w->EncodeAppendedDataOff();  // raw binary, zlib-compressed: no base64
    w->Write();
    entries_.push_back({t, std::string("vtk/") + name});
    last_t_ = t;
    next_ = dt_ * (std::floor((t + tol) / dt_) + 1);
    if (std::chrono::duration<double>(Clock::now() - last_index_).count() > 1.0) write_index();
  }

  void close() override {
    if (!closed_) write_index(), closed_ = true;
  }
  int frames() const override { return int(entries_.size()); }

 private:
  // At the first frame: which bodies are drawn (not ground unless it has a
  // shape, not the bodies a drawing covers) and the sea grid.
  void start(const Workspace& ws, const std::vector<std::pair<int, ElementDrawing>>& drawings) {
    std::set<int> covered;
    for (const auto& [e, d] : drawings)
      if (d.covers_bodies)
        for (int b : model_.forces[e]->bodies()) covered.insert(b);
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (std::size_t b = 0; b < model_.bodies.size(); ++b) {
      const BodyDef& def = model_.bodies[b];
      if (covered.count(int(b)) || (def.kind == BodyKind::Ground && def.shape.kind == BodyShape::Kind::None)) continue;
      templates_.push_back(make_template(int(b), def.shape));
      body_names_.push_back(def.name);
      lo = lo.cwiseMin(ws.kin[b].r), hi = hi.cwiseMax(ws.kin[b].r);
    }
    for (const auto& [e, d] : drawings)
      for (const Vec3& p : d.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    // Cells and body ids of the bodies block: its vertices come first, as VTK orders cells.
    vtkIdType base = 0;
    body_verts_ = vtkSmartPointer<vtkCellArray>::New();
    body_polys_ = vtkSmartPointer<vtkCellArray>::New();
    std::vector<int> vert_ids, poly_ids;
    for (std::size_t i = 0; i < templates_.size(); ++i) {
      const Template& tp = templates_[i];
      if (tp.polys.empty()) {
        body_verts_->InsertNextCell(1, &base);
        vert_ids.push_back(int(i));
      }
      for (const auto& c : tp.polys) {
        std::vector<vtkIdType> ids(c.size());
        for (std::size_t k = 0; k < c.size(); ++k) ids[k] = base + c[k];
        body_polys_->InsertNextCell(vtkIdType(ids.size()), ids.data());
        poly_ids.push_back(int(i));
      }
      base += vtkIdType(tp.points.size());
    }
    body_points_ = base;
    body_ids_ = vtkSmartPointer<vtkIntArray>::New();
    body_ids_->SetName("body_id");
    for (int v : vert_ids) body_ids_->InsertNextValue(v);
    for (int v : poly_ids) body_ids_->InsertNextValue(v);
    std::error_code ec;
    fs::create_directories(out_ / "vtk", ec);
    const VtkSettings& vs = model_.vtk;
    sea_ = vs.sea && !model_.environment->wave_components().empty();
    if (sea_) {
      if (vs.sea_extent) {
        x_[0] = vs.x[0], x_[1] = vs.x[1], y_[0] = vs.y[0], y_[1] = vs.y[1];
      } else {  // the model's plan at the start, with a margin of a fifth of its size, 10 m at least
        if (!(lo.x() <= hi.x())) lo = hi = Vec3::Zero();
        const double pad = std::max(10.0, 0.2 * std::max(hi.x() - lo.x(), hi.y() - lo.y()));
        x_[0] = lo.x() - pad, x_[1] = hi.x() + pad, y_[0] = lo.y() - pad, y_[1] = hi.y() + pad;
      }
    }
    last_index_ = Clock::now();
  }

  vtkSmartPointer<vtkPolyData> bodies(const Workspace& ws) const {
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(body_points_);
    auto vel = array("velocity", 3, body_points_);
    vtkIdType k = 0;
    for (const Template& tp : templates_) {
      const BodyKin& kin = ws.kin[tp.body];
      for (const Vec3& p : tp.points) {
        const Vec3 d = kin.R * p, x = kin.r + d, v = kin.v + kin.w.cross(d);
        pts->SetPoint(k, x.data());
        vel->SetTuple(k, v.data());
        ++k;
      }
    }
    pd->SetPoints(pts);
    pd->SetVerts(body_verts_);
    pd->SetPolys(body_polys_);
    pd->GetPointData()->AddArray(vel);
    pd->GetCellData()->AddArray(body_ids_);
    pd->GetFieldData()->AddArray(names_array(body_names_));
    return pd;
  }

  // Drawn elements of one group: their points, a line cell per segment,
  // the values by name (NaN where an element has no such value).
  vtkSmartPointer<vtkPolyData> polylines(const std::vector<const std::pair<int, ElementDrawing>*>& in) const {
    std::vector<std::string> pnames, snames, names;
    auto note = [](std::vector<std::string>& v, const std::string& n) {
      if (std::find(v.begin(), v.end(), n) == v.end()) v.push_back(n);
    };
    vtkIdType np = 0, ns = 0;
    for (const auto* d : in) {
      for (const auto& [n, v] : d->second.point_values) note(pnames, n);
      for (const auto& [n, v] : d->second.segment_values) note(snames, n);
      np += vtkIdType(d->second.points.size()), ns += vtkIdType(d->second.points.size()) - 1;
      names.push_back(model_.forces[d->first]->name);
    }
    auto pd = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(np);
    vtkNew<vtkCellArray> cells;
    std::vector<vtkSmartPointer<vtkDoubleArray>> pa, sa;
    for (const auto& n : pnames) pa.push_back(array(n, 1, np)), pa.back()->Fill(NAN);
    for (const auto& n : snames) sa.push_back(array(n, 1, ns)), sa.back()->Fill(NAN);
    vtkNew<vtkIntArray> id;
    id->SetName("element_id");
    vtkIdType p0 = 0, s0 = 0;
    for (std::size_t i = 0; i < in.size(); ++i) {
      const ElementDrawing& d = in[i]->second;
      const vtkIdType n = vtkIdType(d.points.size());
      for (vtkIdType k = 0; k < n; ++k) pts->SetPoint(p0 + k, d.points[k].data());
      for (vtkIdType k = 0; k + 1 < n; ++k) {
        const vtkIdType seg[2] = {p0 + k, p0 + k + 1};
        cells->InsertNextCell(2, seg);
        id->InsertNextValue(int(i));
      }
      auto fill = [](std::vector<vtkSmartPointer<vtkDoubleArray>>& arrays, const std::vector<std::string>& names,
                     const std::vector<std::pair<std::string, std::vector<double>>>& values, vtkIdType at,
                     vtkIdType count) {
        for (const auto& [name, v] : values) {
          const auto j = std::find(names.begin(), names.end(), name) - names.begin();
          for (vtkIdType k = 0; k < count && k < vtkIdType(v.size()); ++k) arrays[j]->SetValue(at + k, v[k]);
        }
      };
      fill(pa, pnames, d.point_values, p0, n);
      fill(sa, snames, d.segment_values, s0, n - 1);
      p0 += n, s0 += n - 1;
    }
    pd->SetPoints(pts);
    pd->SetLines(cells);
    for (auto& a : pa) pd->GetPointData()->AddArray(a);
    for (auto& a : sa) pd->GetCellData()->AddArray(a);
    pd->GetCellData()->AddArray(id);
    pd->GetFieldData()->AddArray(names_array(names));
    return pd;
  }

  vtkSmartPointer<vtkStructuredGrid> sea(double t) const {
    const int nx = model_.vtk.points[0], ny = model_.vtk.points[1];
    auto g = vtkSmartPointer<vtkStructuredGrid>::New();
    g->SetDimensions(nx, ny, 1);
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(vtkIdType(nx) * ny);
    auto eta = array("elevation", 1, vtkIdType(nx) * ny);
    const Environment& env = *model_.environment;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double x = x_[0] + (x_[1] - x_[0]) * i / (nx - 1), y = y_[0] + (y_[1] - y_[0]) * j / (ny - 1);
        const double e = env.elevation(x, y, t);
        const vtkIdType k = vtkIdType(j) * nx + i;
        pts->SetPoint(k, x, y, env.water_level + e);
        eta->SetValue(k, e);
      }
    g->SetPoints(pts);
    g->GetPointData()->AddArray(eta);
    return g;
  }

  // animation.pvd: the frames and their times (ParaView's collection format).
  void write_index() {
    std::ofstream f(out_ / "animation.pvd");
    f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
    char buf[64];
    for (const auto& [t, file] : entries_) {
      std::snprintf(buf, sizeof buf, "%.12g", t);
      f << "    <DataSet timestep=\"" << buf << "\" group=\"\" part=\"0\" file=\"" << file << "\"/>\n";
    }
    f << "  </Collection>\n</VTKFile>\n";
    last_index_ = Clock::now();
  }

  const Model& model_;
  fs::path out_;
  double dt_ = 0, next_ = 0, last_t_ = 0;
  std::vector<std::pair<double, std::string>> entries_;
  std::vector<Template> templates_;
  std::vector<std::string> body_names_;
  vtkIdType body_points_ = 0;
  vtkSmartPointer<vtkCellArray> body_verts_, body_polys_;
  vtkSmartPointer<vtkIntArray> body_ids_;
  bool sea_ = false;
  double x_[2] = {0, 0}, y_[2] = {0, 0};
  Clock::time_point last_index_ = Clock::now();
  bool closed_ = false;
};

}  // namespace

bool VtkSeries::available() { return true; }

std::unique_ptr<VtkSeries> VtkSeries::open(const Model& model, const std::filesystem::path& out_dir, std::string& err) {
  std::error_code ec;
  std::filesystem::remove_all(out_dir / "vtk", ec);  // the frames of an earlier run into the same folder
  std::filesystem::create_directories(out_dir / "vtk", ec);
  if (ec) {
    err = "cannot create '" + (out_dir / "vtk").string() + "': " + ec.message();
    return nullptr;
  }
  return std::make_unique<Series>(model, out_dir);
}

#endif

}  // namespace offdyn
