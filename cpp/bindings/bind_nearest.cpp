#include "arrays.hpp"
#include "lianpu/nearest.hpp"

namespace lianpu::bindings {

void bind_nearest(py::module_& m) {
    py::class_<SegmentGrid>(m, "SegmentGrid",
                            R"doc(Segments filed for exact nearest-distance queries.

The distance from a point to the set is the smallest distance to any of its segments,
computed exactly (a uniform grid prunes the search; see cpp/include/lianpu/nearest.hpp).
A SegmentGrid never changes after construction, so any number of threads may query one.

Parameters
----------
starts, ends : array_like, shape (M, 2)
    The segments' end points, any consistent units; M >= 1, finite. A segment may have
    zero length (a point).

Examples
--------
>>> import lianpu._core as core
>>> grid = core.SegmentGrid([[0, 0]], [[10, 0]])
>>> grid.distances([[5, 3], [13, 4], [-1, 0]]).tolist()
[3.0, 5.0, 1.0]
)doc")
        .def(py::init([](ArrayLike starts_obj, ArrayLike ends_obj) {
                 const Doubles starts = points_array(starts_obj, "starts");
                 const Doubles ends =
                     shaped(ends_obj, "ends", {starts.shape(0), 2},
                            "(M, 2) with M = " + std::to_string(starts.shape(0)) + " as starts");
                 py::gil_scoped_release release;
                 return SegmentGrid(vec2s(starts), vec2s(ends),
                                    static_cast<std::size_t>(starts.shape(0)));
             }),
             py::arg("starts"), py::arg("ends"))
        .def_property_readonly("segments", &SegmentGrid::segments, "How many segments, M.")
        .def("__len__", &SegmentGrid::segments)
        .def(
            "distances",
            [](const SegmentGrid& grid, ArrayLike points_obj) {
                const Doubles points = shaped(points_obj, "points", {-1, 2}, "(N, 2)");
                const auto n = static_cast<std::size_t>(points.shape(0));
                auto out = empty<double>({static_cast<py::ssize_t>(n)});
                {
                    py::gil_scoped_release release;
                    grid.distances(vec2s(points), n, out.mutable_data());
                }
                return out;
            },
            py::arg("points"),
            R"doc(The distance from each point to the nearest segment, exactly.

Parameters
----------
points : array_like, shape (N, 2)
    Finite points, the segments' units; N may be 0.

Returns
-------
ndarray, shape (N,)
    Distances, the segments' units (up to the rounding of one point-to-segment distance).
)doc");
}

}  // namespace lianpu::bindings
