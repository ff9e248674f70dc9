// The layout check of OpenVDB files (lib/volume/vdb_layout.cpp) against what OpenVDB writes:
// every value type, compression and half-float setting it knows passes, and its walk ends
// exactly where each grid does; other grids are reported unchecked; a chunk size that does not
// match its node, a truncated grid and a grid past the end of the file are refused.
// White-box, below the C API (links OpenVDB).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "core/error.h"
#include "volume/vdb_layout.h"

// cmocka last: its fail() and skip() macros would rename OpenVDB's and our functions.
extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>
}

namespace {

std::string tmpPath(const std::string& name) {
    const char* dir = std::getenv("LG_TEST_TMP");
    return std::string(dir ? dir : "/tmp") + "/layout_" + name + ".vdb";
}

// Active voxels in several leaves and root children, inactive voxels of two non-background
// values (so mask compression writes its inactive values and selection masks), and tiles at
// every internal level.
template <typename GridT>
typename GridT::Ptr makeGrid(const std::string& name, typename GridT::ValueType unit) {
    using V = typename GridT::ValueType;
    auto grid = GridT::create(V(unit * 0));
    auto acc = grid->getAccessor();
    for (int i = 0; i < 40; ++i) acc.setValue(openvdb::Coord(i * 3, i % 7, -i), V(unit * (i + 1)));
    for (int i = 0; i < 30; ++i) acc.setValueOff(openvdb::Coord(i * 5, 1, 2), V(unit * (i % 2 ? 2 : 3)));
    acc.setValue(openvdb::Coord(100000, -50000, 7), unit);  // another root child
    grid->tree().addTile(1, openvdb::Coord(4096, 0, 0), unit, true);
    grid->tree().addTile(2, openvdb::Coord(-8192, 0, 0), unit, true);
    grid->tree().addTile(3, openvdb::Coord(0, 65536, 0), unit, true);
    grid->setName(name);
    return grid;
}

void write(const std::string& path, const openvdb::GridPtrVec& grids, uint32_t compression) {
    openvdb::io::File file(path);
    file.setCompression(compression);
    file.write(grids);
    file.close();
}

const uint32_t kCompressions[] = {
    openvdb::io::COMPRESS_NONE, openvdb::io::COMPRESS_ACTIVE_MASK, openvdb::io::COMPRESS_ZIP,
    openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK, openvdb::io::COMPRESS_BLOSC,
    openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK};

// The walk counts the nodes OpenVDB will allocate for every walked grid (the root aside).
void expectNodeCounts(const openvdb::GridPtrVec& grids, const lg::VdbLayout& layout) {
    size_t walked = 0;
    for (const openvdb::GridBase::Ptr& grid : grids) {
        const auto counted = layout.nodes.find(grid->getName());
        if (counted == layout.nodes.end()) continue;  // b and the instance: not walked
        ++walked;
        assert_true(counted->second.leaves == grid->baseTree().leafCount() && counted->second.leaves > 0);
        assert_true(counted->second.internal == grid->baseTree().nonLeafCount() - 1);
    }
    assert_int_equal(walked, 7);
}

void everyWrittenLayoutPasses(void**) {
    for (const uint32_t compression : kCompressions)
        for (const bool half : {false, true}) {
            openvdb::GridPtrVec grids{makeGrid<openvdb::FloatGrid>("f", 1.5f),
                                      makeGrid<openvdb::DoubleGrid>("d", 2.5),
                                      makeGrid<openvdb::Int32Grid>("i", 3),
                                      makeGrid<openvdb::Int64Grid>("l", int64_t(4)),
                                      makeGrid<openvdb::Vec3SGrid>("v", openvdb::Vec3s(1, 2, 3)),
                                      makeGrid<openvdb::Vec3DGrid>("w", openvdb::Vec3d(1, -2, 3)),
                                      makeGrid<openvdb::Vec3IGrid>("n", openvdb::Vec3i(1, 2, -3)),
                                      makeGrid<openvdb::BoolGrid>("b", true)};
            for (auto& g : grids) g->setSaveFloatAsHalf(half);
            // A second grid sharing the float grid's tree is written as an instance.
            openvdb::GridBase::Ptr instance = grids[0]->copyGrid();
            instance->setName("f_instance");
            grids.reserve(grids.size() + 1);  // (GCC 12 misreads the growth of an initializer-list vector)
            grids.push_back(instance);
            const std::string path = tmpPath("c" + std::to_string(compression) + (half ? "_half" : ""));
            write(path, grids, compression);
            try {
                const lg::VdbLayout layout = lg::checkVdbLayout(path);
                for (const char* name : {"f", "d", "i", "l", "v", "w", "n"})
                    if (!layout.checked(name))
                        fail_msg("compression %u half %d: grid %s not checked", compression, int(half), name);
                expectNodeCounts(grids, layout);
                assert_false(layout.checked("b"));
                assert_false(layout.checked("f_instance"));
            } catch (const lg::Error& e) {
                fail_msg("compression %u half %d: refused: %s", compression, int(half), e.what());
            }
        }
}

std::vector<char> readAll(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void writeAll(const std::string& path, const std::vector<char>& bytes) {
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

void expectRefused(const std::string& path, const char* why) {
    try {
        lg::checkVdbLayout(path);
        fail_msg("%s: accepted", path.c_str());
    } catch (const lg::Error& e) {
        assert_int_equal(int(e.status()), int(lg::Status::Format));
        if (!std::strstr(e.what(), why)) fail_msg("'%s' does not mention '%s'", e.what(), why);
    }
}

void corruptSizesAreRefused(void**) {
    // One leaf with 3 active floats: its chunk is 12 bytes in 28 (Blosc's 16-byte header, then
    // the values as they are).
    auto grid = openvdb::FloatGrid::create(0.0f);
    for (int i = 0; i < 3; ++i) grid->tree().setValue(openvdb::Coord(i, 0, 0), 1.0f + float(i));
    grid->setName("density");
    const std::string path = tmpPath("small"), bad = tmpPath("bad");
    write(path, {grid}, openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    lg::checkVdbLayout(path);
    const std::vector<char> bytes = readAll(path);
    const int64_t chunk28 = 28;
    const auto found = std::search(bytes.begin(), bytes.end(), reinterpret_cast<const char*>(&chunk28),
                                   reinterpret_cast<const char*>(&chunk28) + 8);
    assert_true(found != bytes.end());
    const size_t at = size_t(found - bytes.begin());
    // What the fuzzer found: a chunk claiming to be stored raw, and larger than its node's buffer
    // (OpenVDB 10 would read the 5796 bytes into the 12-byte buffer).
    std::vector<char> copy = bytes;
    const int64_t raw5796 = -5796;
    std::memcpy(&copy[at], &raw5796, 8);
    writeAll(bad, copy);
    expectRefused(bad, "a raw chunk claims 5796 bytes where its node holds 12");
    // A Blosc header promising more than the node holds.
    copy = bytes;
    const uint32_t more = 5796;
    std::memcpy(&copy[at + 8 + 4], &more, 4);
    writeAll(bad, copy);
    expectRefused(bad, "a Blosc chunk claims 5796 bytes in 28 where its node holds 12 in 28");
    // A compressed chunk claiming more bytes than the grid has left.
    copy = bytes;
    const int64_t huge = int64_t(1) << 55;
    std::memcpy(&copy[at], &huge, 8);
    writeAll(bad, copy);
    expectRefused(bad, "a Blosc chunk claims");
    // Truncated anywhere inside the grid: its descriptor points past the end of the file.
    for (size_t keep = bytes.size() - 1; keep > bytes.size() - 200; keep -= 17) {
        writeAll(bad, std::vector<char>(bytes.begin(), bytes.begin() + long(keep)));
        expectRefused(bad, "outside the file");
    }
    writeAll(bad, std::vector<char>(bytes.begin(), bytes.begin() + 30));
    expectRefused(bad, "");
}

}  // namespace

int main() {
    openvdb::initialize();
    const CMUnitTest tests[] = {
        cmocka_unit_test(everyWrittenLayoutPasses),
        cmocka_unit_test(corruptSizesAreRefused),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
