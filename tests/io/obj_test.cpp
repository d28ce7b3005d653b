// Mesh files (io/obj.h): OBJ statements and index forms, polygon triangulation, materials,
// PLY and STL in both encodings, and clear errors with file and line for bad files.
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/mesh_file.h"
#include "io/obj.h"
#include "io/ply.h"
#include "io/stl.h"
#include "io/test_util.h"

using namespace fluoray;

namespace {

std::string ErrorOf(const std::string &text) {
    try {
        ParseObj(text, "bad.obj", "");
    } catch (const Error &e) {
        return e.what();
    }
    return "no error";
}

double SignedArea2(const Mesh &m, const glm::uvec3 &t) {  // twice the area, z component
    glm::vec3 a = m.positions[t.x], b = m.positions[t.y], c = m.positions[t.z];
    return double((b - a).x) * (c - a).y - double((b - a).y) * (c - a).x;
}

}  // namespace

TEST(Obj, IndexFormsAndNegativeIndices) {
    Mesh m = ParseObj(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
        "f 1 2 3\nf 1/1 2/1 3/1\nf 1//1 2//1 3//1\nf -3/-1/-1 -2/1/1 -1/1/1\n",
        "a.obj", "");
    ASSERT_EQ(m.triangles.size(), 4u);
    for (const glm::uvec3 &t : m.triangles) {
        EXPECT_EQ(m.positions[t.x], glm::vec3(0, 0, 0));
        EXPECT_EQ(m.positions[t.y], glm::vec3(1, 0, 0));
        EXPECT_EQ(m.positions[t.z], glm::vec3(0, 1, 0));
    }
    // (position, normal) pairs: without and with a normal are distinct vertices.
    EXPECT_EQ(m.positions.size(), 6u);
    EXPECT_EQ(m.normals.size(), m.positions.size());
    EXPECT_EQ(m.normals[m.triangles[3].x], glm::vec3(0, 0, 1));
}

TEST(Obj, ConcavePolygonIsEarClippedInsideItsOutline) {
    // An L-shaped hexagon (area 3) whose fan from corner 0 would leave the outline:
    // corner 4 (1, 1) is reflex.
    Mesh m = ParseObj(
        "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
        "f 2 3 4 5 6 1\n",
        "l.obj", "");
    ASSERT_EQ(m.triangles.size(), 4u);  // n − 2
    double area = 0.0;
    for (const glm::uvec3 &t : m.triangles) {
        double a = SignedArea2(m, t);
        EXPECT_GT(a, 0.0);  // same turn as the outline: no folded triangle
        area += 0.5 * a;
    }
    EXPECT_NEAR(area, 3.0, 1e-12);
    // A quad becomes two triangles of the same total area.
    Mesh q = ParseObj("v 0 0 0\nv 3 0 0\nv 3 2 0\nv 0 2 0\nf 1 2 3 4\n", "q.obj", "");
    ASSERT_EQ(q.triangles.size(), 2u);
    EXPECT_NEAR(0.5 * (SignedArea2(q, q.triangles[0]) + SignedArea2(q, q.triangles[1])), 6.0,
                1e-12);
}

TEST(Obj, GroupsAndMaterialsFromTheLibrary) {
    test::TempDir dir;
    {
        std::ofstream mtl(dir.Path("m.mtl"));
        mtl << "newmtl red\nKd 1 0 0\nd 0.5\nnewmtl blue\nKd 0 0 1\nTr 0.25\n";
    }
    std::string obj =
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
        "g first\nusemtl red\nf 1 2 3\no second\nusemtl blue\nf 2 4 3\nf 1 2 4\n";
    Mesh m = ParseObj(obj, dir.Path("a.obj"), dir.Root().string());
    ASSERT_EQ(m.groups.size(), 2u);
    EXPECT_EQ(m.groups[0].name, "first");
    EXPECT_EQ(m.groups[0].triangleCount, 1u);
    EXPECT_EQ(m.groups[1].name, "second");
    EXPECT_EQ(m.groups[1].firstTriangle, 1u);
    EXPECT_EQ(m.groups[1].triangleCount, 2u);
    ASSERT_EQ(m.triangleMaterials.size(), 3u);
    const MeshMaterial &red = m.materials[m.triangleMaterials[0]];
    const MeshMaterial &blue = m.materials[m.triangleMaterials[2]];
    EXPECT_EQ(red.diffuse, glm::vec3(1, 0, 0));
    EXPECT_FLOAT_EQ(red.alpha, 0.5f);
    EXPECT_EQ(blue.diffuse, glm::vec3(0, 0, 1));
    EXPECT_FLOAT_EQ(blue.alpha, 0.75f);  // Tr = 1 − d
    // Without normals in the file: unit area-weighted normals (this square faces +z).
    for (const glm::vec3 &n : m.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);
}

TEST(Obj, MalformedFilesGiveClearErrors) {
    const std::string v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    EXPECT_NE(ErrorOf(v3 + "f 1 2 4\n").find("bad.obj:4: vertex index 4 is outside 1 to 3"),
              std::string::npos);
    EXPECT_NE(ErrorOf(v3 + "f 0 1 2\n").find("bad.obj:4: vertex index 0"), std::string::npos);
    EXPECT_NE(ErrorOf(v3 + "f -4 1 2\n").find("bad.obj:4"), std::string::npos);
    EXPECT_NE(ErrorOf("v 0 zero 0\n").find("bad.obj:1: vertex coordinate: \"zero\""),
              std::string::npos);
    EXPECT_NE(ErrorOf("v 0 0\n").find("bad.obj:1: missing vertex coordinate"), std::string::npos);
    EXPECT_NE(ErrorOf("v 0 nan 0\n").find("not a finite number"), std::string::npos);
    EXPECT_NE(ErrorOf(v3 + "f 1 2\n").find("at least 3 corners"), std::string::npos);
    EXPECT_NE(ErrorOf(v3 + "f 1//9 2 3\n").find("normal index 9"), std::string::npos);
    EXPECT_NE(ErrorOf(v3 + "f 1/x 2 3\n").find("is not an index"), std::string::npos);
    EXPECT_NE(ErrorOf(v3 + "f 1/1/1/1 2 3\n").find("too many '/'"), std::string::npos);
    EXPECT_NE(ErrorOf(v3 + "frob 1 2 3\n").find("bad.obj:4: unknown statement \"frob\""),
              std::string::npos);
    EXPECT_NE(ErrorOf(v3).find("bad.obj: no faces"), std::string::npos);
    EXPECT_NE(ErrorOf("\x7f"
                      "ELF\x01\x01\n")
                  .find("unknown statement"),
              std::string::npos);
    EXPECT_THROW(ReadMesh("/nonexistent/x.obj"), Error);
    {  // a directory named like a mesh: an error naming it, not an empty mesh
        test::TempDir dir;
        std::filesystem::create_directory(dir.Path("folder.obj"));
        try {
            ReadMesh(dir.Path("folder.obj"));
            ADD_FAILURE() << "a directory was read as a mesh";
        } catch (const Error &e) {
            EXPECT_NE(std::string(e.what()).find("folder.obj"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
        }
    }
    Mesh m;
    EXPECT_THROW(ParseMtl("Kd 1 0 0\n", "m.mtl", &m), Error);  // before newmtl
    EXPECT_THROW(ParseMtl("newmtl a\nKd 2 0 0\n", "m.mtl", &m), Error);
}

TEST(Obj, WriteReadRoundTrip) {
    test::TempDir dir;
    Mesh m =
        ParseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.25 0.125 1e-7\nf 1 2 3\nf 1 2 4\n", "a.obj", "");
    WriteObj(dir.Path("b.obj"), m);
    Mesh back = ReadMesh(dir.Path("b.obj"));
    EXPECT_EQ(back.positions, m.positions);
    EXPECT_EQ(back.triangles, m.triangles);
    for (size_t i = 0; i < m.normals.size(); ++i)
        EXPECT_NEAR(glm::length(back.normals[i] - m.normals[i]), 0.0f, 1e-6f);
}

TEST(Ply, AsciiAndBinaryGiveTheSameMesh) {
    std::string ascii =
        "ply\nformat ascii 1.0\ncomment x\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
    Mesh a = ParsePly(ascii, "a.ply");
    std::string bin =
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n";
    const float xyz[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    bin.append(reinterpret_cast<const char *>(xyz), sizeof xyz);
    bin.push_back(char(4));
    const int32_t idx[4] = {0, 1, 2, 3};
    bin.append(reinterpret_cast<const char *>(idx), sizeof idx);
    Mesh b = ParsePly(bin, "b.ply");
    ASSERT_EQ(a.triangles.size(), 2u);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.triangles, b.triangles);
    // Counts the body cannot hold, bad indices and truncation are errors, not allocations.
    std::string huge = bin;
    huge.replace(huge.find("vertex 4"), 8, "vertex 4000000000");
    EXPECT_THROW(ParsePly(huge, "h.ply"), Error);
    std::string badIndex = ascii;
    badIndex.replace(badIndex.find("4 0 1 2 3"), 9, "4 0 1 2 9");
    EXPECT_THROW(ParsePly(badIndex, "i.ply"), Error);
    EXPECT_THROW(ParsePly(bin.substr(0, bin.size() - 3), "t.ply"), Error);
    EXPECT_THROW(ParsePly("ply\nformat binary_big_endian 1.0\nend_header\n", "e.ply"), Error);
}

TEST(Stl, AsciiAndBinaryMergeSharedCorners) {
    std::string ascii =
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
        "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\n"
        "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    Mesh a = ParseStl(ascii, "a.stl");
    EXPECT_EQ(a.triangles.size(), 2u);
    EXPECT_EQ(a.positions.size(), 4u);
    std::string bin(80, ' ');
    uint32_t n = 2;
    bin.append(reinterpret_cast<const char *>(&n), 4);
    const float tris[2][12] = {{0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 1, 0},
                               {0, 0, 1, 0, 0, 0, 1, 1, 0, 0, 1, 0}};
    for (const auto &t : tris) {
        bin.append(reinterpret_cast<const char *>(t), 48);
        bin.append(2, '\0');
    }
    Mesh b = ParseStl(bin, "b.stl");
    EXPECT_EQ(b.positions, a.positions);
    EXPECT_EQ(b.triangles, a.triangles);
    EXPECT_THROW(ParseStl(bin.substr(0, bin.size() - 1), "t.stl"), Error);  // not ascii either
    EXPECT_THROW(ParseStl("solid x\nvertex 0 0 0\n", "v.stl"), Error);
}
