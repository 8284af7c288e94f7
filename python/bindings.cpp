// granseg._core: the library's Simulation for Python (pybind11). The grains' arrays come
// back as numpy arrays that own copies (ordered by grain id), so none dangles after the
// engine reorders its grains; errors become granseg.InputError (a ValueError),
// granseg.InstabilityError and granseg.StoppedError (RuntimeErrors) with the command
// line's one-line message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <optional>
#include <string>

#include "granseg/granseg.hpp"

namespace py = pybind11;

namespace {

py::array_t<double> rows_of(const granseg::GrainTable& t) {
  py::array_t<double> a({static_cast<py::ssize_t>(t.size()), static_cast<py::ssize_t>(t.width())});
  std::copy(t.values().begin(), t.values().end(), a.mutable_data());
  return a;
}

template <class T>
py::array_t<T> array_of(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// A value of the `set` dict as --set text: strings as they are, numbers and booleans as
// TOML writes them, lists as TOML arrays.
std::string set_text(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) {
    std::string s = py::repr(v).cast<std::string>();
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string s = "[";
    bool first = true;
    for (const auto& item : v) {
      s += (first ? "" : ", ") + set_text(item);
      first = false;
    }
    return s + "]";
  }
  throw py::type_error("granseg: a `set` value must be a string, number, boolean or list");
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "granseg's simulation engine (see the granseg package)";
  static py::exception<granseg::Error> input(m, "InputError", PyExc_ValueError);
  static py::exception<granseg::Error> unstable(m, "InstabilityError", PyExc_RuntimeError);
  static py::exception<granseg::Error> stopped(m, "StoppedError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const granseg::Error& e) {
      switch (e.kind()) {
        case granseg::ErrorKind::input: input(e.what()); return;
        case granseg::ErrorKind::unstable: unstable(e.what()); return;
        case granseg::ErrorKind::stopped: stopped(e.what()); return;
        case granseg::ErrorKind::output: PyErr_SetString(PyExc_OSError, e.what()); return;
      }
    }
  });

  py::class_<granseg::Simulation>(m, "Simulation")
      .def(py::init([](std::optional<std::string> config, py::object set, std::optional<std::uint64_t> seed,
                       std::optional<int> threads) {
             granseg::SimulationOptions o;
             if (config) o.config_file = *config;
             if (!set.is_none())
               for (const auto& [k, v] : set.cast<py::dict>()) o.set.emplace_back(py::str(k).cast<std::string>(), set_text(v));
             o.seed = seed;
             o.threads = threads.value_or(0);
             py::gil_scoped_release unlocked;
             return granseg::Simulation(std::move(o));
           }),
           py::arg("config") = py::none(), py::arg("set") = py::none(), py::arg("seed") = py::none(),
           py::arg("threads") = py::none())
      .def("advance", &granseg::Simulation::advance, py::arg("steps"), py::call_guard<py::gil_scoped_release>(),
           "`steps` time steps from the current state")
      .def("run", &granseg::Simulation::run, py::arg("out"), py::call_guard<py::gil_scoped_release>(),
           "the whole run, from its start, into the run directory `out`, as `granseg run` does")
      .def_property_readonly("dimension", &granseg::Simulation::dimension)
      .def_property_readonly("grains", &granseg::Simulation::grains)
      .def_property_readonly("time", &granseg::Simulation::time)
      .def_property_readonly("cycle", &granseg::Simulation::cycle)
      .def_property_readonly("step", &granseg::Simulation::step)
      .def_property_readonly("steps_per_cycle", &granseg::Simulation::steps_per_cycle)
      .def_property_readonly("config_toml", &granseg::Simulation::config_toml)
      .def_property_readonly("positions", [](const granseg::Simulation& s) { return rows_of(s.positions()); })
      .def_property_readonly("velocities", [](const granseg::Simulation& s) { return rows_of(s.velocities()); })
      .def_property_readonly("spins", [](const granseg::Simulation& s) {
        py::array_t<double> a = rows_of(s.spins());
        return s.dimension() == 2 ? py::array(a.attr("reshape")(-1)) : py::array(a);
      })
      .def_property_readonly("diameters", [](const granseg::Simulation& s) { return array_of(s.diameters()); })
      .def_property_readonly("species", [](const granseg::Simulation& s) { return array_of(s.species()); })
      .def_property_readonly("ids", [](const granseg::Simulation& s) { return array_of(s.ids()); });
  m.def("version", &granseg::version);
}
