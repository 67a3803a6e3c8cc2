// Off-screen rendering with no X server: DISPLAY unset, OSMesa context, VTK pipeline.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vtkActor.h>
#include <vtkRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkUnsignedCharArray.h>
#include <vtkCellData.h>
#include <vtkPointData.h>
#include <vtkWindowToImageFilter.h>

#include <vtkDoubleArray.h>
#include <vtkPNGReader.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPolyDataReader.h>

#include "fields_fixture.hpp"
#include "render/map_figure.hpp"
#include "render/offscreen_window.hpp"
#include "render/paraview_export.hpp"
#include "render/render_stage.hpp"
#include "render/snapshot_figure.hpp"
#include "render/xy_chart.hpp"
#include "analysis/analyze.hpp"
#include "core/preset.hpp"
#include "core/run_folder.hpp"
#include "core/sha256.hpp"
#include <map>
#include "core/atomic_file.hpp"
#include "render/ratio_chart.hpp"
#include "test_util.hpp"

namespace {

/// Every figure must come out with no X server: DISPLAY goes, except when the test runs
/// the Xvfb backend on purpose (SFS_GL_BACKEND=glx under xvfb-run).
void headless() {
  if (!sfs::render::OffscreenWindow::glx_backend()) ::unsetenv("DISPLAY");
}

std::vector<unsigned char> render_sphere(int w, int h) {
  sfs::render::OffscreenWindow win(w, h);
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(48), sphere->SetPhiResolution(48);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(sphere->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(1.0, 0.0, 0.0);
  actor->GetProperty()->SetAmbient(1.0), actor->GetProperty()->SetDiffuse(0.0);
  vtkNew<vtkRenderer> ren;
  ren->AddActor(actor);
  ren->SetBackground(0.0, 0.0, 1.0);
  win.window()->AddRenderer(ren);
  win.window()->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win.window());
  grab->ShouldRerenderOff();
  grab->SetInputBufferTypeToRGB();
  grab->Update();
  auto* px = vtkUnsignedCharArray::SafeDownCast(grab->GetOutput()->GetPointData()->GetScalars());
  std::vector<unsigned char> out(px->GetPointer(0), px->GetPointer(0) + px->GetNumberOfValues());
  return out;
}

}  // namespace

TEST(Render, OffscreenWithoutDisplay) {
  headless();
  const int w = 160, h = 120;
  const auto img = render_sphere(w, h);
  ASSERT_EQ(img.size(), static_cast<std::size_t>(w * h * 3));
  auto at = [&](int x, int y, int c) { return img[3 * (y * w + x) + c]; };
  EXPECT_GT(at(w / 2, h / 2, 0), 200);  // the red sphere in the middle
  EXPECT_LT(at(w / 2, h / 2, 2), 50);
  EXPECT_LT(at(2, 2, 0), 50);           // blue background in the corner
  EXPECT_GT(at(2, 2, 2), 200);
  EXPECT_EQ(render_sphere(w, h), img);  // the same input gives the same bytes
}

TEST(Render, LegendGoesWhereItHidesNoData) {
  const sfs::render::ChartStyle style;
  std::vector<std::pair<double, double>> rising;  // a curve rising to the top right
  for (int i = 0; i <= 100; ++i) rising.emplace_back(i / 100.0, i / 100.0);
  auto at = sfs::render::place_legend(rising, 5, 24, style);
  EXPECT_TRUE(at.top && !at.right) << "a rising curve leaves the top left free";
  EXPECT_FALSE(at.extend_y);
  std::vector<std::pair<double, double>> falling;
  for (int i = 0; i <= 100; ++i) falling.emplace_back(i / 100.0, 1.0 - i / 100.0);
  at = sfs::render::place_legend(falling, 5, 24, style);
  EXPECT_TRUE(at.top && at.right);
  // Data in every corner: the axis is extended on the legend's side, past the data.
  std::vector<std::pair<double, double>> full;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) full.emplace_back(i / 40.0, 2.0 + j / 40.0);
  at = sfs::render::place_legend(full, 5, 24, style);
  ASSERT_TRUE(at.extend_y);
  EXPECT_LT(at.y_min, 2.0);
  EXPECT_GT(at.y_max, 3.0);
  if (at.top) EXPECT_GT(at.y_max - 3.0, 0.1 * (at.y_max - at.y_min));
  else EXPECT_GT(2.0 - at.y_min, 0.1 * (at.y_max - at.y_min));
}

TEST(Render, CrossSectionVtiHoldsEachBinAsACell) {
  // Bins are cells of an image one node larger, its nodes on the bin edges: ParaView then
  // shows each bin's own value over it instead of interpolating between bin centres.
  auto f = sfs::test::synthetic_fields(7, 5);
  sfs::test::TempDir dir;
  std::vector<double> theta(35);
  for (std::size_t i = 0; i < theta.size(); ++i) theta[i] = 0.01 * static_cast<double>(i);
  sfs::render::write_cross_section_vti(dir / "fields.vti", f, {{"theta", theta}});
  vtkNew<vtkXMLImageDataReader> r;
  r->SetFileName((dir / "fields.vti").string().c_str());
  r->Update();
  auto* img = r->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  EXPECT_EQ(dims[0], 8);
  EXPECT_EQ(dims[2], 6);
  EXPECT_EQ(img->GetNumberOfCells(), 35);
  EXPECT_EQ(img->GetPointData()->GetNumberOfArrays(), 0);
  auto* vel = vtkDoubleArray::SafeDownCast(img->GetCellData()->GetArray("velocity"));
  ASSERT_NE(vel, nullptr);
  EXPECT_EQ(vel->GetNumberOfComponents(), 3);
  // Cell (ix = 3, iz = 2), component y, against the written array.
  EXPECT_EQ(vel->GetComponent(2 * 7 + 3, 1), f.at("velocity")(2, 3, 1));
  auto* th = vtkDoubleArray::SafeDownCast(img->GetCellData()->GetArray("theta"));
  ASSERT_NE(th, nullptr);
  EXPECT_EQ(th->GetValue(17), 0.17);
  double origin[3];
  img->GetOrigin(origin);
  EXPECT_DOUBLE_EQ(origin[0], f.grid.x.front() - 0.5 * f.grid.spacing);
  EXPECT_DOUBLE_EQ(origin[2], f.grid.z.front() - 0.5 * f.grid.spacing);
  // The cell holding the centre of bin (3, 2) is that bin.
  double centre[3] = {f.grid.x[3], 0.0, f.grid.z[2]};
  int sub = 0;
  double pcoords[3], weights[8];
  EXPECT_EQ(img->FindCell(centre, nullptr, -1, 1e-6, sub, pcoords, weights), 2 * 7 + 3);
}

TEST(Render, RatioChartShowsZonePointsAndFit) {
  headless();
  sfs::render::RatioPanel p;
  for (int k = -40; k <= 40; ++k) {
    const double th = 0.02 * k;
    p.theta.push_back(th), p.ratio.push_back(0.35 - 0.3 * th * th), p.zone.push_back(std::abs(k) < 25);
  }
  p.a = 0.35, p.c = -0.3;
  p.y_title = "σ23/σ33";
  sfs::test::TempDir dir;
  sfs::render::ChartStyle style;
  style.width = 600, style.height = 450, style.font_size = 18;
  sfs::render::render_ratio_chart(dir / "fig2.png", p, style);
  vtkNew<vtkPNGReader> r;
  r->SetFileName((dir / "fig2.png").string().c_str());
  r->Update();
  auto* px = vtkUnsignedCharArray::SafeDownCast(r->GetOutput()->GetPointData()->GetScalars());
  ASSERT_NE(px, nullptr);
  const int nc = px->GetNumberOfComponents();
  int black = 0, red = 0, white = 0;
  for (vtkIdType i = 0; i < px->GetNumberOfTuples(); ++i) {
    const double R = px->GetComponent(i, 0), G = px->GetComponent(i, 1), B = px->GetComponent(i, nc > 2 ? 2 : 0);
    if (R < 60 && G < 60 && B < 60) ++black;
    if (R > 180 && G < 60 && B < 60) ++red;
    if (R > 240 && G > 240 && B > 240) ++white;
  }
  EXPECT_GT(white, 600 * 450 / 2);  // mostly background
  EXPECT_GT(black, 200);            // zone markers (and text)
  EXPECT_GT(red, 50);               // markers outside the zone
}

namespace {
struct Png {
  int w = 0, h = 0, nc = 0;
  vtkSmartPointer<vtkUnsignedCharArray> px;
  [[nodiscard]] double at(int x, int y, int c) const { return px->GetComponent(y * w + x, c); }
};
Png read_png(const std::filesystem::path& path) {
  vtkNew<vtkPNGReader> r;
  r->SetFileName(path.string().c_str());
  r->Update();
  int dims[3];
  r->GetOutput()->GetDimensions(dims);
  Png p;
  p.w = dims[0], p.h = dims[1];
  p.px = vtkUnsignedCharArray::SafeDownCast(r->GetOutput()->GetPointData()->GetScalars());
  p.nc = p.px->GetNumberOfComponents();
  return p;
}
}  // namespace

TEST(Render, MapContourPixelsLieOnTheAnalyticContourAndColoursMatchTheMap) {
  headless();
  sfs::render::MapPanel p;
  for (int i = 0; i < 40; ++i) p.x.push_back(-18 + 0.9 * i + 0.45);
  for (int k = 0; k < 24; ++k) p.z.push_back(0.9 * k + 0.45);
  for (int k = 0; k < 24; ++k)
    for (int i = 0; i < 40; ++i) {
      const double x = p.x[i], z = p.z[k];
      p.values.push_back(k > 20 ? std::nan("") : std::exp(-x * x / 25.0) * (1 + z));
      p.contour.push_back(x * x + (z - 10) * (z - 10));  // level 36: a circle of radius 6
    }
  p.contour_level = 36.0, p.log10 = true, p.title = "γ̇ [1/t0]";
  sfs::render::ChartStyle style;
  style.width = 900, style.height = 600, style.font_size = 24;
  sfs::test::TempDir dir;
  const auto area = sfs::render::render_map(dir / "map.png", p, style);
  const auto img = read_png(dir / "map.png");
  auto to_data = [&](int px, int py, double& x, double& z) {
    x = area.xmin + (px - area.x0) / (area.x1 - area.x0) * (area.xmax - area.xmin);
    z = area.zmin + (py - area.y0) / (area.y1 - area.y0) * (area.zmax - area.zmin);
  };
  int on = 0, off = 0;
  for (int py = static_cast<int>(area.y0) + 3; py < static_cast<int>(area.y1) - 3; ++py)
    for (int px = static_cast<int>(area.x0) + 3; px < static_cast<int>(area.x1) - 3; ++px) {
      if (img.at(px, py, 0) > 40 || img.at(px, py, 1) > 40 || img.at(px, py, 2) > 40) continue;  // not black
      double x, z;
      to_data(px, py, x, z);
      const double miss = std::fabs(std::hypot(x, z - 10.0) - 6.0);
      (miss < 0.4 ? on : off) += 1;
    }
  EXPECT_GT(on, 150) << "dashed contour pixels";
  EXPECT_EQ(off, 0) << "black pixels away from the contour";
  // The colour at a cell far from the contour is the map's colour of its value.
  const int i = 4, k = 5;
  const int px = static_cast<int>(area.x0 + (p.x[i] - area.xmin) / (area.xmax - area.xmin) * (area.x1 - area.x0));
  const int py = static_cast<int>(area.y0 + (p.z[k] - area.zmin) / (area.zmax - area.zmin) * (area.y1 - area.y0));
  double rgb[3];
  sfs::render::map_colour(p, p.values[k * 40 + i], rgb);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.at(px, py, c), 255.0 * rgb[c], 4.0) << c;
  // A masked cell is grey.
  const int pyg = static_cast<int>(area.y0 + (p.z[22] - area.zmin) / (area.zmax - area.zmin) * (area.y1 - area.y0));
  EXPECT_NEAR(img.at(px, pyg, 0), 191.0, 4.0);
}

TEST(Render, StageWritesEveryFigureDeterministically) {
  headless();
  // A run folder made by the real simulate and analyze stages would take minutes; the
  // analysis test's synthetic fields serve (written by analyze_stage).
  sfs::test::TempDir dir;
  const auto r = sfs::test::run_sfsreport("presets show ci");
  ASSERT_EQ(r.exit_code, 0);
  sfs::RunFolder run(dir.path());
  run.create();
  const auto p = sfs::parse_preset(nlohmann::json::parse(r.output));
  auto fields = sfs::test::synthetic_fields(14, 11);
  fields.preset = p.to_json();  // made for this preset, as analyze checks
  sfs::write_fields(run.fields(), fields);
  sfs::analysis::analyze_stage(p, run, run.dir());
  auto small = p;
  small.render.width = 400, small.render.height = 300, small.render.font_size = 12;
  const auto figs = sfs::render::render_stage(small, run, run.figures());
  EXPECT_GE(figs.size(), 17u);
  std::map<std::string, std::string> first;
  for (const auto& f : figs) {
    ASSERT_TRUE(std::filesystem::exists(run.figures() / f.file)) << f.file;
    EXPECT_FALSE(f.caption.empty());
    first[f.file] = sfs::sha256_file(run.figures() / f.file);
  }
  EXPECT_TRUE(std::filesystem::exists(run.figures() / "cross_section.vti"));
  EXPECT_TRUE(std::filesystem::exists(run.figures() / "manifest.json"));
  (void)sfs::render::render_stage(small, run, run.figures());
  for (const auto& [file, hash] : first) EXPECT_EQ(sfs::sha256_file(run.figures() / file), hash) << file;
}

TEST(Render, SnapshotVtpReadsBackAndTheFigureShowsGrains) {
  headless();
  sfs::Snapshot s;
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 4; ++k) {
      s.x.push_back(i - 2.0), s.y.push_back(0.0), s.z.push_back(k + 0.5), s.radius.push_back(0.5);
      s.vx.push_back(0.0), s.vy.push_back(0.1 * (i - 2)), s.vz.push_back(0.0);
    }
  sfs::test::TempDir dir;
  sfs::render::write_snapshot_vtp(dir / "s.vtp", s);
  vtkNew<vtkXMLPolyDataReader> r;
  r->SetFileName((dir / "s.vtp").string().c_str());
  r->Update();
  ASSERT_EQ(r->GetOutput()->GetNumberOfPoints(), 20);
  auto* vel = vtkDoubleArray::SafeDownCast(r->GetOutput()->GetPointData()->GetArray("velocity"));
  ASSERT_NE(vel, nullptr);
  EXPECT_EQ(vel->GetComponent(7, 1), s.vy[7]);
  double p[3];
  r->GetOutput()->GetPoint(7, p);
  EXPECT_EQ(p[2], s.z[7]);
  sfs::render::ChartStyle style;
  style.width = 400, style.height = 300, style.font_size = 12;
  sfs::render::render_snapshot(dir / "s.png", s, false, 0.2, style);
  const auto img = read_png(dir / "s.png");
  int coloured = 0;
  for (int y = 0; y < img.h; ++y)
    for (int x = 0; x < img.w; ++x)
      if (std::fabs(img.at(x, y, 0) - img.at(x, y, 2)) > 60) ++coloured;  // red or blue grains
  EXPECT_GT(coloured, 1000);
}

TEST(Render, FallsBackToXvfbWhenOsmesaIsUnavailable) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run (package xvfb) not installed";
  headless();
  sfs::test::TempDir dir;
  const auto shown = sfs::test::run_sfsreport("presets show ci");
  ASSERT_EQ(shown.exit_code, 0);
  sfs::RunFolder run(dir.path());
  run.create();
  auto j = nlohmann::json::parse(shown.output);
  j["render"]["width"] = 400, j["render"]["height"] = 300, j["render"]["font_size"] = 12;
  sfs::write_text_atomic(run.preset(), j.dump(2));
  const auto p = sfs::parse_preset(j);
  auto fields = sfs::test::synthetic_fields(14, 11);
  fields.preset = p.to_json();
  sfs::write_fields(run.fields(), fields);
  sfs::analysis::analyze_stage(p, run, run.dir());
  const auto r = sfs::test::run_sfsreport("render " + dir.path().string(), "SFS_OSMESA_DISABLE=1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(run.figures() / "map_velocity.png"));
  // run.log gets every line (the terminal is quiet under CI=true).
  const auto log = sfs::read_text(run.log());
  EXPECT_NE(log.find("falling back to Xvfb"), std::string::npos) << log;
  EXPECT_NE(log.find("GLX on Xvfb"), std::string::npos) << log;
}
