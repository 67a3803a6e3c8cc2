#include "render/paraview_export.hpp"

#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkCellData.h>
#include <vtkXMLImageDataWriter.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/units.hpp"
#include "render/figure_io.hpp"
#include "render/vtk_messages.hpp"

namespace sfs::render {

void write_cross_section_vti(const std::filesystem::path& path, const Fields& f, const ExtraMaps& extra) {
  route_vtk_messages_to_log();
  const auto nx = static_cast<int>(f.grid.nx()), nz = static_cast<int>(f.grid.nz());
  // Bins are cells, not points: the image has one node more than bins along x and z, its
  // nodes on the bin edges, so ParaView shows each bin's value over the bin instead of
  // interpolating between bin centres. One node layer in y (a 2-D image in the x-z plane).
  vtkNew<vtkImageData> img;
  img->SetDimensions(nx + 1, 1, nz + 1);
  img->SetOrigin(f.grid.x.front() - 0.5 * f.grid.spacing, 0.0, f.grid.z.front() - 0.5 * f.grid.spacing);
  img->SetSpacing(f.grid.spacing, 1.0, f.grid.spacing);
  // VTK cell order: x fastest, then z -- the same as our [iz][ix] layout.
  auto add = [&](const std::string& name, const std::vector<double>& v, int ncomp) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name.c_str());
    a->SetNumberOfComponents(ncomp);
    a->SetNumberOfTuples(static_cast<vtkIdType>(nx) * nz);
    for (std::size_t i = 0; i < v.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), v[i]);
    if (ncomp == 6)
      for (int q = 0; q < 6; ++q) a->SetComponentName(q, std::string(tensor_component_names[q]).c_str());
    img->GetCellData()->AddArray(a);
  };
  for (const auto& [name, arr] : f.arrays) add(name, arr.values(), static_cast<int>(arr.ncomp()));
  for (const auto& [name, v] : extra) {
    if (v.size() != static_cast<std::size_t>(nx) * nz)
      throw RuntimeError("map '" + name + "' has " + std::to_string(v.size()) + " values for a " +
                         std::to_string(nz) + " x " + std::to_string(nx) + " grid");
    add(name, v, 1);
  }
  vtkNew<vtkXMLImageDataWriter> w;
  w->SetInputData(img);
  w->SetDataModeToBinary();
  write_vtk_xml(w, path);
}

}  // namespace sfs::render
