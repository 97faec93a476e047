// SPDX-License-Identifier: GPL-3.0-or-later
// The triangulated shell: sizes, material map, grading, the closed thin
// solid (watertight, outward, volume), and the STL / VTK files.
#include "core/Error.hpp"
#include "surface/ShellSurfaceMesh.hpp"
#include "surface/SurfaceWriters.hpp"

#include <gtest/gtest.h>

#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/boost/graph/helpers.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace snapfoam::shell;
namespace fs = std::filesystem;
namespace PMP = CGAL::Polygon_mesh_processing;

namespace {

Eigen::VectorXd curled() { return Eigen::Vector3d(15.0, -20.0, 40.0); }

SurfaceState curledState(const Eigen::VectorXd& q = curled())
{
    return ShellSurface(Kinematics::paperAnsatz(), Planform{}, SurfaceModel::LargeRotation).state(q);
}

// A fresh directory per test, removed at the end.
class TempDir {
public:
    TempDir()
    {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path()
                / ("snapfoam-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
        fs::create_directories(path_);
    }
    ~TempDir() { fs::remove_all(path_); }
    std::string file(const std::string& name) const { return (path_ / name).string(); }

private:
    fs::path path_;
};

std::string slurp(const std::string& path)
{
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST(ShellSurfaceMesh, SheetHasGridSizesAndMaterialPoints)
{
    const SurfaceState s = curledState();
    ShellMeshOptions o;
    o.nx = 30;
    o.ny = 7;
    const ShellMesh mesh = buildShellMesh(s, o);
    EXPECT_EQ(mesh.number_of_vertices(), 31u * 8u);
    EXPECT_EQ(mesh.number_of_faces(), 2u * 30u * 7u);
    EXPECT_FALSE(CGAL::is_closed(mesh));  // a sheet has a rim
    const MaterialMap material = materialMap(mesh);
    for (auto v : mesh.vertices()) {
        const auto& m = material[v];
        EXPECT_GE(m.x(), 0.0);
        EXPECT_LE(m.x(), 0.33);
        EXPECT_LE(std::abs(m.y()), 0.075 + 1e-15);
        const Eigen::Vector3d S = s.position(m.x(), m.y());
        const auto& p = mesh.point(v);
        EXPECT_LT((Eigen::Vector3d(p.x(), p.y(), p.z()) - S).norm(), 1e-15);
    }
    // Every face normal agrees with the analytic normal at its centroid.
    for (auto f : mesh.faces()) {
        const auto n = PMP::compute_face_normal(f, mesh);
        double x = 0, y = 0;
        for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
            x += material[v].x() / 3;
            y += material[v].y() / 3;
        }
        const Eigen::Vector3d a = s.frame(x, y).n;
        EXPECT_GT(a.dot(Eigen::Vector3d(n.x(), n.y(), n.z())), 0.99);
    }
}

// Each cell is at most 2 Lx/nx long and turns at most 2 Theta/nx (grading
// 0.5), with the turning computed here by the exact theta = w_x(x, 0).
TEST(ShellSurfaceMesh, StationsBoundLengthAndTurningPerCell)
{
    const Eigen::VectorXd q = Eigen::Vector3d(15.0, -80.0, 40.0);  // kappa = 15 - 80 x
    const SurfaceState s = curledState(q);
    const int nx = 50;
    const auto xs = gradedStations(s, nx, 0.5);
    ASSERT_EQ(xs.size(), 51u);
    EXPECT_EQ(xs.front(), 0.0);
    EXPECT_EQ(xs.back(), 0.33);
    // Total turning of |15 - 80 x| over [0, 0.33], by hand.
    const double x0 = 15.0 / 80.0;
    const auto theta = [](double x) { return 15 * x - 40 * x * x; };
    const double total = theta(x0) + (theta(x0) - theta(0.33));
    EXPECT_NEAR(s.totalTurning(), total, 1e-3 * total);
    double smallest = 1, largest = 0;
    for (int i = 0; i < nx; ++i) {
        const double dx = xs[i + 1] - xs[i];
        ASSERT_GT(dx, 0.0);
        EXPECT_LE(dx, 2 * 0.33 / nx * (1 + 1e-6));
        // turning over the cell, split at the inflexion
        double turn = std::abs(theta(xs[i + 1]) - theta(xs[i]));
        if (xs[i] < x0 && xs[i + 1] > x0)
            turn = std::abs(theta(x0) - theta(xs[i])) + std::abs(theta(xs[i + 1]) - theta(x0));
        EXPECT_LE(turn, 2 * total / nx * (1 + 1e-3));
        smallest = std::min(smallest, dx);
        largest = std::max(largest, dx);
    }
    // Refined at the root (kappa = 15) and coarse near the inflexion.
    EXPECT_LT(xs[1] - xs[0], 0.33 / nx);
    EXPECT_GT(largest, 1.3 * smallest);

    // A flat state gives uniform stations.
    const auto flat = gradedStations(curledState(Eigen::Vector3d(0.0, 0.0, 10.0)), 10, 0.5);
    for (int i = 0; i <= 10; ++i) EXPECT_NEAR(flat[i], 0.033 * i, 1e-12);
}

// q4 = 0 makes the surface developable (p(x) + y e_y), so its area is
// exactly Lx Ly and the offset solid has volume t Lx Ly (Steiner, K = 0),
// up to the chord error of the grid.
TEST(ShellSurfaceMesh, ThinSolidIsWatertightOutwardWithTheRightVolume)
{
    const SurfaceState s = curledState(Eigen::Vector3d(15.0, -20.0, 0.0));
    ShellMeshOptions o;
    o.nx = 100;
    o.ny = 10;
    o.thickness = 2e-3;
    o.rejectSelfIntersection = true;
    const ShellMesh mesh = buildShellMesh(s, o);
    EXPECT_TRUE(CGAL::is_closed(mesh));
    EXPECT_TRUE(PMP::is_outward_oriented(mesh));
    EXPECT_EQ(mesh.number_of_vertices(), 2u * 101u * 11u);
    EXPECT_EQ(mesh.number_of_faces(), 4u * 100u * 10u + 4u * (100u + 10u));
    const double volume = PMP::volume(mesh);
    EXPECT_NEAR(volume, 2e-3 * 0.33 * 0.15, 1e-3 * 2e-3 * 0.33 * 0.15);

    // The sheet of the same state has area Lx Ly (up to chord error).
    o.thickness = 0.0;
    EXPECT_NEAR(PMP::area(buildShellMesh(s, o)), 0.33 * 0.15, 1e-3 * 0.33 * 0.15);

    // The paper's curled state (with lateral curvature) is also a valid solid.
    o.thickness = 1e-3;
    const ShellMesh paper = buildShellMesh(curledState(), o);
    EXPECT_TRUE(CGAL::is_closed(paper));
    EXPECT_TRUE(PMP::is_outward_oriented(paper));
    EXPECT_GT(PMP::volume(paper), 0.0);
}

TEST(ShellSurfaceMesh, RejectsBadOptions)
{
    const SurfaceState s = curledState();
    const auto with = [](auto change) {
        ShellMeshOptions o;
        change(o);
        return o;
    };
    EXPECT_THROW(buildShellMesh(s, with([](auto& o) { o.nx = 0; })), InputError);
    EXPECT_THROW(buildShellMesh(s, with([](auto& o) { o.ny = -3; })), InputError);
    EXPECT_THROW(buildShellMesh(s, with([](auto& o) { o.thickness = -1e-3; })), InputError);
    EXPECT_THROW(buildShellMesh(s, with([](auto& o) { o.thickness = NAN; })), InputError);
    EXPECT_THROW(buildShellMesh(s, with([](auto& o) { o.curvatureGrading = 1.0; })), InputError);
    // A solid thicker than the radius of curvature (1/15 m) folds inside out.
    EXPECT_THROW(buildShellMesh(s, with([](auto& o) {
                     o.nx = 40;
                     o.ny = 8;
                     o.thickness = 0.3;
                     o.rejectSelfIntersection = true;
                 })),
                 InputError);
}

TEST(SurfaceWriters, StlAsciiRoundTrip)
{
    TempDir dir;
    ShellMeshOptions o;
    o.nx = 12;
    o.ny = 5;
    o.thickness = 1e-3;
    const ShellMesh mesh = buildShellMesh(curledState(), o);
    const std::string path = dir.file("shell.stl");
    writeStlAscii(path, mesh, "aileron");

    std::ifstream in(path);
    std::string line, first, last;
    std::getline(in, first);
    EXPECT_EQ(first, "solid aileron");
    std::size_t facets = 0, vertices = 0, ends = 0;
    std::vector<Eigen::Vector3d> corners;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string word;
        words >> word;
        if (word == "facet") ++facets;
        if (word == "endfacet") ++ends;
        if (word == "vertex") {
            Eigen::Vector3d p;
            words >> p[0] >> p[1] >> p[2];
            corners.push_back(p);
            ++vertices;
        }
        if (!line.empty()) last = line;
    }
    EXPECT_EQ(last, "endsolid aileron");
    EXPECT_EQ(facets, mesh.number_of_faces());
    EXPECT_EQ(ends, facets);
    EXPECT_EQ(vertices, 3 * facets);
    // Every corner read back is a mesh point (to float precision).
    std::size_t k = 0;
    for (auto f : mesh.faces())
        for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
            const auto& p = mesh.point(v);
            EXPECT_LT((corners[k++] - Eigen::Vector3d(p.x(), p.y(), p.z())).norm(), 1e-8);
        }
    EXPECT_THROW(writeStlAscii(path, mesh, "two words"), InputError);
    EXPECT_THROW(writeStlAscii(dir.file("no/such/dir.stl"), mesh), InputError);
}

TEST(SurfaceWriters, StlBinaryLayout)
{
    TempDir dir;
    ShellMeshOptions o;
    o.nx = 9;
    o.ny = 4;
    const ShellMesh mesh = buildShellMesh(curledState(), o);
    const std::string path = dir.file("shell.stl");
    writeStlBinary(path, mesh);
    const std::size_t facets = mesh.number_of_faces();
    ASSERT_EQ(fs::file_size(path), 84 + 50 * facets);

    std::ifstream in(path, std::ios::binary);
    char header[80];
    in.read(header, 80);
    EXPECT_NE(std::string(header, 5), "solid");  // would read as ASCII
    EXPECT_NE(std::string(header, 80).find("shell"), std::string::npos);
    unsigned char count[4];
    in.read(reinterpret_cast<char*>(count), 4);
    EXPECT_EQ(count[0] | count[1] << 8 | count[2] << 16 | std::uint32_t(count[3]) << 24, facets);
    // First facet: normal, then its first corner (little-endian floats).
    float values[12];
    in.read(reinterpret_cast<char*>(values), sizeof values);  // test host is little endian
    const auto f0 = *mesh.faces().begin();
    const std::set<double> firstCorners = [&] {
        std::set<double> xs;
        for (auto v : CGAL::vertices_around_face(mesh.halfedge(f0), mesh)) xs.insert(mesh.point(v).x());
        return xs;
    }();
    EXPECT_NEAR(Eigen::Vector3d(values[0], values[1], values[2]).norm(), 1.0, 1e-6);
    bool matched = false;
    for (double x : firstCorners) matched |= std::abs(x - values[3]) < 1e-7;
    EXPECT_TRUE(matched);
}

TEST(SurfaceWriters, VtpAndPvd)
{
    TempDir dir;
    const SurfaceState s = curledState();
    ShellMeshOptions o;
    o.nx = 6;
    o.ny = 3;
    const ShellMesh mesh = buildShellMesh(s, o);
    writeVtp(dir.file("shell_0.vtp"), mesh, s, 0.5);
    const std::string vtp = slurp(dir.file("shell_0.vtp"));
    EXPECT_NE(vtp.find("NumberOfPoints=\"28\" NumberOfPolys=\"36\""), std::string::npos);
    for (const char* name : {"\"material\"", "\"normal\"", "\"w_xx\"", "\"w_yy\"", "\"w_xy\"", "\"q\""})
        EXPECT_NE(vtp.find(name), std::string::npos) << name;
    // q as field data, in order.
    const auto at = vtp.find("Name=\"q\"");
    std::istringstream qs(vtp.substr(vtp.find('\n', at) + 1));
    double q1, q3, q4;
    qs >> q1 >> q3 >> q4;
    EXPECT_EQ(q1, 15.0);
    EXPECT_EQ(q3, -20.0);
    EXPECT_EQ(q4, 40.0);

    writePvd(dir.file("series.pvd"), {{0.0, "shell_0.vtp"}, {12.5, "shell&1.vtp"}});
    const std::string pvd = slurp(dir.file("series.pvd"));
    EXPECT_NE(pvd.find("type=\"Collection\""), std::string::npos);
    EXPECT_NE(pvd.find("timestep=\"12.5\""), std::string::npos);
    EXPECT_NE(pvd.find("file=\"shell&amp;1.vtp\""), std::string::npos);
}
