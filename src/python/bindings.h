#pragma once
// What the source files of the Python module share: the array checks, the
// object library with its lazily built recognizer, and the registration
// function of each part.

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <Eigen/Core>

#include "dsavoid/library/object_library.h"
#include "dsavoid/perception/recognition.h"

namespace dsavoid {
namespace python {

namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// An (N, columns) C-order float64 view of `object`, or ValueError naming it.
Array Table(const py::handle& object, Eigen::Index columns, const char* name);

/// `values` as a vector, or ValueError "<name> must be finite".
Eigen::VectorXd FiniteVector(const std::vector<double>& values,
                             const char* name);

/// json.loads(text).
py::object FromJson(const std::string& text);

/// An object library and its recognizer. The recognizer (PPF training,
/// about 0.5-2 s per entry) is built at the first Get().
struct PyLibrary {
  ObjectLibrary library;
  std::string folder;
  std::once_flag built;
  std::unique_ptr<Recognizer> recognizer;

  const Recognizer& Get();
};

/// The stream scene, ObjectPipeline, WorldModel and validation parts.
void RegisterWorld(py::module_& m);
void RegisterStream(py::module_& m);
void RegisterValidate(py::module_& m);

}  // namespace python
}  // namespace dsavoid
