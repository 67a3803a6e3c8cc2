// Off-screen rendering with no X server: DISPLAY unset, OSMesa context, VTK pipeline.
#include <gtest/gtest.h>

#include <cstdlib>
#include <vtkActor.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPointData.h>
#include <vtkWindowToImageFilter.h>

#include <vtkDoubleArray.h>
#include <vtkPNGReader.h>
#include <vtkXMLImageDataReader.h>

#include "fields_fixture.hpp"
#include "render/offscreen_window.hpp"
#include "render/paraview_export.hpp"
#include "render/ratio_chart.hpp"
#include "test_util.hpp"

namespace {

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
  ::unsetenv("DISPLAY");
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

TEST(Render, CrossSectionVtiReadsBackWithVtksReader) {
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
  EXPECT_EQ(dims[0], 7);
  EXPECT_EQ(dims[2], 5);
  auto* vel = vtkDoubleArray::SafeDownCast(img->GetPointData()->GetArray("velocity"));
  ASSERT_NE(vel, nullptr);
  EXPECT_EQ(vel->GetNumberOfComponents(), 3);
  // Point (ix = 3, iz = 2), component y, against the written array.
  EXPECT_EQ(vel->GetComponent(2 * 7 + 3, 1), f.at("velocity")(2, 3, 1));
  auto* th = vtkDoubleArray::SafeDownCast(img->GetPointData()->GetArray("theta"));
  ASSERT_NE(th, nullptr);
  EXPECT_EQ(th->GetValue(17), 0.17);
  double origin[3];
  img->GetOrigin(origin);
  EXPECT_EQ(origin[0], f.grid.x.front());
  EXPECT_EQ(origin[2], f.grid.z.front());
}

TEST(Render, RatioChartShowsZonePointsAndFit) {
  ::unsetenv("DISPLAY");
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
