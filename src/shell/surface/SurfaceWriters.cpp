// SPDX-License-Identifier: GPL-3.0-or-later
#include "surface/SurfaceWriters.hpp"

#include "core/Error.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <vector>

namespace snapfoam::shell {

namespace {

using Vertex = ShellMesh::Vertex_index;
using Face = ShellMesh::Face_index;

std::ofstream openForWriting(const std::string& path, bool binary)
{
    std::ofstream out(path, binary ? std::ios::binary : std::ios::out);
    if (!out) throw InputError("cannot open '" + path + "' for writing");
    return out;
}

void finish(std::ofstream& out, const std::string& path)
{
    out.close();
    if (!out) throw InputError("error while writing '" + path + "'");
}

void checkSolidName(const std::string& name)
{
    if (name.empty()) throw InputError("STL solid name is empty");
    for (char c : name)
        if (std::isspace(static_cast<unsigned char>(c)))
            throw InputError("STL solid name '" + name + "' contains white space");
}

// The three corners of a triangle, and its unit normal (zero if degenerate).
struct Triangle {
    std::array<Eigen::Vector3d, 3> p;
    Eigen::Vector3d n;
};

Triangle triangle(const ShellMesh& mesh, Face f)
{
    Triangle t;
    int k = 0;
    for (Vertex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
        SNAPFOAM_ASSERT(k < 3, "shell mesh face is not a triangle");
        const auto& q = mesh.point(v);
        t.p[k++] = {q.x(), q.y(), q.z()};
    }
    SNAPFOAM_ASSERT(k == 3, "shell mesh face is not a triangle");
    const Eigen::Vector3d c = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]);
    t.n = c.norm() > 0 ? Eigen::Vector3d(c.normalized()) : Eigen::Vector3d::Zero();
    return t;
}

// STL is little endian whatever the host is.
void putFloat(std::ofstream& out, double value)
{
    const float f = static_cast<float>(value);
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    const char bytes[4] = {char(bits & 0xff), char((bits >> 8) & 0xff), char((bits >> 16) & 0xff),
                           char((bits >> 24) & 0xff)};
    out.write(bytes, 4);
}

void putUint32(std::ofstream& out, std::uint32_t v)
{
    const char bytes[4] = {char(v & 0xff), char((v >> 8) & 0xff), char((v >> 16) & 0xff),
                           char((v >> 24) & 0xff)};
    out.write(bytes, 4);
}

std::string xmlEscape(const std::string& s)
{
    std::string r;
    for (char c : s) {
        switch (c) {
            case '&': r += "&amp;"; break;
            case '<': r += "&lt;"; break;
            case '>': r += "&gt;"; break;
            case '"': r += "&quot;"; break;
            default: r += c;
        }
    }
    return r;
}

}  // namespace

void writeStlAscii(const std::string& path, const ShellMesh& mesh, const std::string& solidName)
{
    checkSolidName(solidName);
    auto out = openForWriting(path, false);
    out << std::setprecision(9) << std::scientific;  // float precision, what STL stores
    out << "solid " << solidName << '\n';
    for (Face f : mesh.faces()) {
        const Triangle t = triangle(mesh, f);
        out << "  facet normal " << t.n[0] << ' ' << t.n[1] << ' ' << t.n[2] << "\n    outer loop\n";
        for (const auto& p : t.p) out << "      vertex " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
        out << "    endloop\n  endfacet\n";
    }
    out << "endsolid " << solidName << '\n';
    finish(out, path);
}

void writeStlBinary(const std::string& path, const ShellMesh& mesh, const std::string& solidName)
{
    checkSolidName(solidName);
    if (mesh.number_of_faces() > std::numeric_limits<std::uint32_t>::max())
        throw InputError("too many facets for a binary STL");
    auto out = openForWriting(path, true);
    std::array<char, 80> header{};
    const std::string text = "snapfoam shell mesh, name " + solidName;
    std::memcpy(header.data(), text.data(), std::min(text.size(), header.size()));
    out.write(header.data(), header.size());
    putUint32(out, static_cast<std::uint32_t>(mesh.number_of_faces()));
    for (Face f : mesh.faces()) {
        const Triangle t = triangle(mesh, f);
        for (int k = 0; k < 3; ++k) putFloat(out, t.n[k]);
        for (const auto& p : t.p)
            for (int k = 0; k < 3; ++k) putFloat(out, p[k]);
        out.write("\0\0", 2);  // attribute byte count
    }
    finish(out, path);
}

void writeVtp(const std::string& path, const ShellMesh& mesh, const SurfaceState& state,
              double time)
{
    const MaterialMap material = materialMap(mesh);
    const OffsetMap offset = offsetMap(mesh);
    // Surface_mesh may hold removed elements: number the live vertices.
    std::vector<std::size_t> index(mesh.number_of_vertices() + mesh.number_of_removed_vertices());
    std::size_t count = 0;
    for (Vertex v : mesh.vertices()) index[v.idx()] = count++;

    auto out = openForWriting(path, false);
    out << std::setprecision(17);
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
           "<PolyData>\n<FieldData>\n";
    const Eigen::VectorXd& q = state.q();
    out << "<DataArray type=\"Float64\" Name=\"q\" NumberOfTuples=\"" << q.size()
        << "\" format=\"ascii\">\n";
    for (int j = 0; j < q.size(); ++j) out << q[j] << '\n';
    out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"time\" NumberOfTuples=\"1\" "
           "format=\"ascii\">\n" << time << "\n</DataArray>\n</FieldData>\n";
    out << "<Piece NumberOfPoints=\"" << count << "\" NumberOfPolys=\"" << mesh.number_of_faces()
        << "\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (Vertex v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
    out << "</DataArray>\n</Points>\n";

    out << "<PointData Normals=\"normal\">\n";
    out << "<DataArray type=\"Float64\" Name=\"material\" NumberOfComponents=\"2\" format=\"ascii\">\n";
    for (Vertex v : mesh.vertices()) out << material[v].x() << ' ' << material[v].y() << '\n';
    out << "</DataArray>\n";
    out << "<DataArray type=\"Float64\" Name=\"normal\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (Vertex v : mesh.vertices()) {
        // The bottom face of a solid (negative offset) faces the other way.
        const Eigen::Vector3d n = state.frame(material[v].x(), material[v].y()).n
                                  * (offset[v] < 0 ? -1.0 : 1.0);
        out << n[0] << ' ' << n[1] << ' ' << n[2] << '\n';
    }
    out << "</DataArray>\n";
    out << "<DataArray type=\"Float64\" Name=\"offset\" format=\"ascii\">\n";
    for (Vertex v : mesh.vertices()) out << offset[v] << '\n';
    out << "</DataArray>\n";
    const char* names[3] = {"w_xx", "w_yy", "w_xy"};
    for (int c = 0; c < 3; ++c) {
        out << "<DataArray type=\"Float64\" Name=\"" << names[c] << "\" format=\"ascii\">\n";
        for (Vertex v : mesh.vertices()) {
            const SurfaceCurvatures k = state.curvatures(material[v].x(), material[v].y());
            out << (c == 0 ? k.wxx : c == 1 ? k.wyy : k.wxy) << '\n';
        }
        out << "</DataArray>\n";
    }
    out << "</PointData>\n<Polys>\n";
    out << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (Face f : mesh.faces()) {
        for (Vertex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) out << index[v.idx()] << ' ';
        out << '\n';
    }
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    std::size_t end = 0;
    for (Face f : mesh.faces()) {
        end += mesh.degree(f);
        out << end << '\n';
    }
    out << "</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n";
    finish(out, path);
}

void writePvd(const std::string& path, const std::vector<PvdEntry>& entries)
{
    for (const auto& e : entries) requireFinite(e.time, "pvd time of '" + e.file + "'");
    auto out = openForWriting(path, false);
    out << std::setprecision(17);
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "<Collection>\n";
    for (const auto& e : entries) {
        out << "  <DataSet timestep=\"" << e.time << "\" group=\"\" part=\"0\" file=\""
            << xmlEscape(e.file) << "\"/>\n";
    }
    out << "</Collection>\n</VTKFile>\n";
    finish(out, path);
}

}  // namespace snapfoam::shell
