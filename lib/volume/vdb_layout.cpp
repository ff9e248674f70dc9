#include "volume/vdb_layout.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <vector>

#include <boost/uuid/uuid.hpp>
#include <boost/uuid/uuid_io.hpp>
#include <openvdb/io/Compression.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/io.h>
#include <openvdb/math/Transform.h>
#include <openvdb/openvdb.h>

#include "core/error.h"

namespace lg {
namespace {

constexpr int64_t kVdbMagic = 0x56444220;
// Files from before per-node mask compression (2013) are refused rather than checked.
constexpr uint32_t kOldestVersion = openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION;

struct ValueLayout {
    uint32_t bytes;      // sizeof(ValueType)
    uint32_t halfBytes;  // its size when saved as half floats (0: integer values, never halved)
};

bool knownTree(const std::string& type, ValueLayout& layout) {
    static const std::map<std::string, ValueLayout> trees = {
        {"Tree_float_5_4_3", {4, 2}},  {"Tree_double_5_4_3", {8, 2}}, {"Tree_int32_5_4_3", {4, 0}},
        {"Tree_int64_5_4_3", {8, 0}},  {"Tree_vec3s_5_4_3", {12, 6}}, {"Tree_vec3d_5_4_3", {24, 6}},
        {"Tree_vec3i_5_4_3", {12, 0}},
    };
    const auto it = trees.find(type);
    if (it == trees.end()) return false;
    layout = it->second;
    return true;
}

// Reads a stretch of the file [start, end) that a corrupt file may lie about: every read and
// skip is checked against the end first, and reads go through a buffer of their own, so that
// skipping many small chunks stays in memory instead of costing the stream a seek each.
class ClaimReader {
public:
    // Starts at the stream's position; `label` names the file or grid and `limit` the end in
    // messages ("the grid", "the file").
    ClaimReader(std::istream& in, uint64_t end, std::string label, const char* limit)
        : in_(in), at_(uint64_t(std::max<std::streamoff>(in.tellg(), 0))), streamAt_(at_), end_(end),
          label_(std::move(label)), limit_(limit) {}

    uint64_t position() const { return at_; }
    uint64_t end() const { return end_; }

    void readBytes(void* out, uint64_t n, const char* what) {
        need(n, what);
        char* to = static_cast<char*>(out);
        while (n > 0) {
            if (next_ == buffer_.size()) refill(what);
            const size_t take = size_t(std::min<uint64_t>(n, buffer_.size() - next_));
            std::memcpy(to, buffer_.data() + next_, take);
            to += take;
            next_ += take;
            n -= take;
        }
    }
    template <typename T>
    T read(const char* what) {
        T value;
        readBytes(&value, sizeof value, what);
        return value;
    }
    // A uint32 length and that many bytes, as io::readString stores them.
    std::string string(const char* what) {
        const uint32_t length = read<uint32_t>(what);
        mustFit(length, what);  // before allocating what the file claims (fuzz_vdb: 858 MB in 80 KB)
        std::string text(length, '\0');
        readBytes(text.data(), text.size(), what);
        return text;
    }
    // Blosc's 16-byte header (version, flags, type size, then the uncompressed, block and
    // compressed sizes): decompression trusts it, so callers compare it with what they expect.
    void bloscSizes(uint32_t& uncompressed, uint32_t& compressed, const char* what) {
        unsigned char header[16];
        readBytes(header, sizeof header, what);
        std::memcpy(&uncompressed, header + 4, 4);
        std::memcpy(&compressed, header + 12, 4);
    }
    static constexpr uint32_t kBloscHeaderBytes = 16;
    void skip(uint64_t n, const char* what) {
        need(n, what);
        const uint64_t buffered = buffer_.size() - next_;
        if (n <= buffered) {
            next_ += size_t(n);
            return;
        }
        in_.seekg(std::streamoff(n - buffered), std::ios_base::cur);
        if (!in_) fault(std::string("cannot read ") + what);
        streamAt_ += n - buffered;
        buffer_.clear();
        next_ = 0;
    }
    [[noreturn]] void fault(const std::string& what) const { fail(Status::Format, label_ + ": " + what); }

private:
    void mustFit(uint64_t n, const char* what) const {
        if (at_ > end_ || n > end_ - at_) fault(std::string(what) + " runs past the end of " + limit_);
    }
    void need(uint64_t n, const char* what) {
        mustFit(n, what);
        at_ += n;
    }
    // Refills grow from 64 KB to 1 MB: a few descriptor or metadata lengths read little, a tree
    // walk soon reads in large blocks.
    void refill(const char* what) {
        buffer_.resize(size_t(std::min<uint64_t>(refillBytes_, end_ - streamAt_)));
        refillBytes_ = std::min(refillBytes_ * 2, kBufferBytes);
        in_.read(buffer_.data(), std::streamsize(buffer_.size()));
        if (!in_ || buffer_.empty()) fault(std::string("cannot read ") + what);
        streamAt_ += buffer_.size();
        next_ = 0;
    }

    static constexpr size_t kBufferBytes = size_t(1) << 20;
    std::istream& in_;
    uint64_t at_;        // file position of the next byte consumed
    uint64_t streamAt_;  // file position of the stream: the end of the buffered bytes
    const uint64_t end_;
    const std::string label_;
    const char* limit_;
    std::vector<char> buffer_;
    size_t next_ = 0;
    size_t refillBytes_ = size_t(1) << 16;
};

// Reads one grid's topology and buffers the way RootNode / InternalNode / LeafNode and
// io::readCompressedValues of OpenVDB 10 do, skipping the values.
class GridWalker {
public:
    // `label` names the grid in messages; reading starts at the stream's position.
    GridWalker(std::istream& in, uint64_t end, const std::string& label, ValueLayout layout, bool half,
               uint32_t compression)
        : in_(in, end, label, "the grid"), layout_(layout), half_(half && layout.halfBytes > 0),
          compression_(compression) {}

    VdbLayout::Nodes counted;

    void walk() {
        nodes();
        // A grid written by OpenVDB ends where its last node does: anything else means this
        // walk and OpenVDB's reader would not see the same nodes.
        if (in_.position() != in_.end())
            in_.fault("its nodes end at byte " + std::to_string(in_.position()) + " but the grid at byte " +
                      std::to_string(in_.end()));
    }

private:
    void nodes() {
        in_.skip(4, "the tree's buffer count");  // TreeBase::readTopology
        in_.skip(layout_.bytes, "the background value");
        const uint32_t tiles = in_.read<uint32_t>("the root tile count");
        const uint32_t children = in_.read<uint32_t>("the root child count");
        if (tiles == 0 && children == 0) return;  // an empty tree has no buffers
        in_.skip(uint64_t(tiles) * (12 + layout_.bytes + 1), "the root tiles");
        // The root keeps its children in a map by origin (a later duplicate replaces an earlier
        // one) and reads their buffers in that order.
        std::map<std::array<int32_t, 3>, std::vector<uint16_t>> roots;
        for (uint32_t c = 0; c < children; ++c) {
            std::array<int32_t, 3> origin{};
            in_.readBytes(origin.data(), sizeof origin, "a root child's origin");
            std::vector<uint16_t>& leaves = roots[origin];
            leaves.clear();
            internal(5, [&] {
                internal(4, [&] {
                    leaves.push_back(mask(9, "a leaf's value mask"));
                    ++counted.leaves;
                });
            });
        }
        for (const auto& [origin, leaves] : roots)
            for (const uint16_t active : leaves) {
                if (mask(9, "a leaf buffer's value mask") != active)
                    in_.fault("a leaf's buffer and its topology disagree on its active voxels");
                values(512, active);
            }
    }

    // An internal node of 2^(3·log2Dim) entries: child mask, value mask, its values, its children.
    template <typename Child>
    void internal(int log2Dim, Child child) {
        ++counted.internal;
        const uint32_t size = 1u << (3 * log2Dim);
        std::vector<uint64_t> childMask(size / 64);
        in_.readBytes(childMask.data(), size / 8, "an internal node's child mask");
        const uint32_t active = mask(3 * log2Dim, "an internal node's value mask");
        values(size, active);
        for (const uint64_t word : childMask)
            for (int b = __builtin_popcountll(word); b > 0; --b) child();
    }

    // Reads a node mask of 2^log2Size bits and returns how many are on.
    uint32_t mask(int log2Size, const char* what) {
        const size_t words = (size_t(1) << log2Size) / 64;
        uint64_t buffer[512];  // up to 2^15 bits
        in_.readBytes(buffer, words * 8, what);
        uint32_t on = 0;
        for (size_t w = 0; w < words; ++w) on += uint32_t(__builtin_popcountll(buffer[w]));
        return on;
    }

    // io::readCompressedValues for a node of `count` values, `active` of them on in its mask.
    void values(uint32_t count, uint32_t active) {
        using namespace openvdb::io;
        const int8_t metadata = in_.read<int8_t>("a node's value metadata");
        if (metadata == NO_MASK_AND_ONE_INACTIVE_VAL || metadata == MASK_AND_ONE_INACTIVE_VAL ||
            metadata == MASK_AND_TWO_INACTIVE_VALS)
            in_.skip(uint64_t(layout_.bytes) * (metadata == MASK_AND_TWO_INACTIVE_VALS ? 2 : 1), "inactive values");
        if (metadata == MASK_AND_NO_INACTIVE_VALS || metadata == MASK_AND_ONE_INACTIVE_VAL ||
            metadata == MASK_AND_TWO_INACTIVE_VALS)
            in_.skip(count / 8, "a selection mask");
        uint64_t stored = count;
        if ((compression_ & COMPRESS_ACTIVE_MASK) && metadata != NO_MASK_AND_ALL_VALS) stored = active;
        if (half_) {
            if (stored == 0) return;  // HalfReader reads nothing at all then
            chunk(stored * layout_.halfBytes);
        } else {
            chunk(stored * layout_.bytes);
        }
    }

    // io::readData: one chunk that must hold exactly `expected` bytes.
    void chunk(uint64_t expected) {
        using namespace openvdb::io;
        if (!(compression_ & (COMPRESS_BLOSC | COMPRESS_ZIP))) {
            in_.skip(expected, "raw values");
            return;
        }
        const int64_t claimed = in_.read<int64_t>("a chunk size");
        if (claimed <= 0) {  // stored uncompressed
            if (claimed == INT64_MIN || uint64_t(-claimed) != expected)
                in_.fault("a raw chunk claims " + std::to_string(claimed == INT64_MIN ? 0 : -claimed) +
                      " bytes where its node holds " + std::to_string(expected));
            in_.skip(expected, "a raw chunk");
            return;
        }
        if (compression_ & COMPRESS_BLOSC) {
            if (claimed < ClaimReader::kBloscHeaderBytes)
                in_.fault("a Blosc chunk of " + std::to_string(claimed) + " bytes has no header");
            uint32_t uncompressed, compressed;
            in_.bloscSizes(uncompressed, compressed, "a Blosc header");
            if (uncompressed != expected || compressed != uint64_t(claimed))
                in_.fault("a Blosc chunk claims " + std::to_string(uncompressed) + " bytes in " +
                      std::to_string(compressed) + " where its node holds " + std::to_string(expected) + " in " +
                      std::to_string(claimed));
            in_.skip(uint64_t(claimed) - ClaimReader::kBloscHeaderBytes, "a Blosc chunk");
        } else {
            in_.skip(uint64_t(claimed), "a zip chunk");  // zlib bounds its output by the node's size
        }
    }

    ClaimReader in_;
    const ValueLayout layout_;
    const bool half_;
    const uint32_t compression_;
};

// Reads ahead through the length-prefixed parts OpenVDB parses itself (grid descriptors,
// metadata, a transform's map name) and checks every length it would allocate against the bytes
// the file has: its readString and metadata readers allocate, and fill, whatever a file claims.
// Leaves the stream where it found it, for OpenVDB to parse the same bytes.
class LengthCheck {
public:
    LengthCheck(std::istream& in, uint64_t fileSize, const std::string& label)
        : stream_(in), start_(in.tellg()), in_(in, fileSize, label, "the file") {}
    ~LengthCheck() {
        stream_.clear();
        stream_.seekg(start_);
    }

    // GridDescriptor::read: unique name, type name, instance parent, three stream positions.
    void descriptor() {
        in_.string("a grid name");
        in_.string("a grid type");
        in_.string("an instance parent name");
        in_.skip(24, "grid positions");
    }

    // MetaMap::readMeta: a count, then name, type name, byte count and value per entry.
    void metaMap() {
        const uint32_t count = in_.read<uint32_t>("a metadata count");
        for (uint32_t i = 0; i < count; ++i) {
            in_.string("a metadata name");
            const std::string type = in_.string("a metadata type");
            const uint32_t bytes = in_.read<uint32_t>("a metadata size");
            if (type == openvdb::io::DelayedLoadMetadata::staticTypeName()) {
                delayedLoad(bytes);
            } else if (openvdb::Metadata::isRegisteredType(type) && type != openvdb::StringMetadata::staticTypeName()) {
                // A fixed-size value is read at its own size, whatever the file says.
                const openvdb::Index32 own = openvdb::Metadata::createMetadata(type)->size();
                if (bytes != own)
                    in_.fault("a " + type + " metadata value claims " + std::to_string(bytes) + " bytes, not " +
                              std::to_string(own));
                in_.skip(bytes, "a metadata value");
            } else {
                in_.skip(bytes, "a metadata value");  // strings and unknown types are read at the claimed size
            }
        }
    }

    // math::Transform::read begins with its map's type name.
    void transformName() { in_.string("a transform type"); }

private:
    // io::DelayedLoadMetadata (per-leaf masks and compressed sizes, often Blosc-compressed): the
    // counts it allocates must fit the file, and each Blosc header must promise what it holds.
    void delayedLoad(uint32_t bytes) {
        if (bytes == 0) return;
        const uint64_t startAt = in_.position();
        const uint32_t count = in_.read<uint32_t>("a delayed-load count");
        if (count > in_.end() / 64) in_.fault("delayed-load metadata claims " + std::to_string(count) + " leaves");
        for (const uint32_t valueBytes : {1u, 8u}) {  // the masks, then the compressed sizes
            const uint32_t stored = in_.read<uint32_t>("a delayed-load buffer size");
            if (valueBytes == 8 && stored == UINT32_MAX) break;  // no compressed sizes
            if (stored == 0) {
                in_.skip(uint64_t(count) * valueBytes, "a delayed-load buffer");
                continue;
            }
            if (stored < ClaimReader::kBloscHeaderBytes) in_.fault("a delayed-load Blosc buffer has no header");
            uint32_t uncompressed, compressed;
            in_.bloscSizes(uncompressed, compressed, "a delayed-load Blosc header");
            // OpenVDB pads buffers under 128 bytes up to 128 before compressing them.
            const uint64_t values = uint64_t(count) * valueBytes;
            if (uncompressed < values || uncompressed > std::max<uint64_t>(values, 128) || compressed != stored)
                in_.fault("a delayed-load Blosc buffer does not match its count");
            in_.skip(stored - ClaimReader::kBloscHeaderBytes, "a delayed-load buffer");
        }
        if (in_.position() - startAt > bytes) in_.fault("delayed-load metadata runs past its size");
        in_.skip(bytes - (in_.position() - startAt), "delayed-load metadata");
    }

    std::istream& stream_;
    const std::streamoff start_;
    ClaimReader in_;
};

}  // namespace

VdbLayout checkVdbLayout(const std::string& path, const std::vector<std::string>& trees) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(Status::Io, "cannot open '" + path + "' for reading");
    in.seekg(0, std::ios_base::end);
    const uint64_t fileSize = uint64_t(in.tellg());
    in.seekg(0);
    const std::string where = "'" + path + "': ";
    VdbLayout layoutOut;
    try {
        // The header as io::Archive::readHeader reads it (from version 222 on).
        int64_t magic = 0;
        uint32_t version = 0, libraryMajor = 0, libraryMinor = 0;
        char hasOffsets = 0;
        in.read(reinterpret_cast<char*>(&magic), 8);
        if (!in || magic != kVdbMagic) fail(Status::Format, where + "not an OpenVDB file");
        in.read(reinterpret_cast<char*>(&version), 4);
        in.read(reinterpret_cast<char*>(&libraryMajor), 4);
        in.read(reinterpret_cast<char*>(&libraryMinor), 4);
        in.read(&hasOffsets, 1);
        if (!in) fail(Status::Format, where + "truncated header");
        if (version < kOldestVersion)
            fail(Status::Format, where + "OpenVDB file format " + std::to_string(version) + " predates " +
                                     std::to_string(kOldestVersion) + " (2013); re-save it with a current OpenVDB");
        if (!hasOffsets) fail(Status::Format, where + "written as a stream without grid offsets; save it as a file");
        boost::uuids::uuid uuid;
        in >> uuid;
        openvdb::io::setVersion(in, openvdb::VersionId(libraryMajor, libraryMinor), version);
        LengthCheck(in, fileSize, where + "file metadata").metaMap();
        openvdb::MetaMap fileMeta;
        fileMeta.readMeta(in);
        int32_t gridCount = -1;
        in.read(reinterpret_cast<char*>(&gridCount), 4);
        if (!in || gridCount < 0) fail(Status::Format, where + "bad grid count");
        // Descriptors sit before their grids; each one says where the next begins.
        std::vector<openvdb::io::GridDescriptor> descriptors;
        for (int32_t g = 0; g < gridCount; ++g) {
            LengthCheck(in, fileSize, where + "grid " + std::to_string(g)).descriptor();
            openvdb::io::GridDescriptor gd;
            gd.read(in);
            const int64_t gridPos = gd.getGridPos(), endPos = gd.getEndPos();
            if (!in || gridPos < 0 || endPos < gridPos || uint64_t(endPos) > fileSize)
                fail(Status::Format, where + "grid " + std::to_string(g) + " lies outside the file");
            descriptors.push_back(gd);
            in.seekg(endPos);
        }
        for (const openvdb::io::GridDescriptor& gd : descriptors) {
            const std::string name = openvdb::io::GridDescriptor::nameAsString(gd.uniqueName());
            const std::string label = where + "grid '" + name + "'";
            in.clear();
            in.seekg(gd.getGridPos());
            // Compression, metadata and transform as io::Archive reads them, by OpenVDB itself
            // once their lengths are known to fit; OpenVDB reads these of every grid on open.
            uint32_t compression = 0;
            in.read(reinterpret_cast<char*>(&compression), 4);
            LengthCheck(in, fileSize, label).metaMap();
            openvdb::MetaMap meta;
            meta.readMeta(in);
            LengthCheck(in, fileSize, label).transformName();
            openvdb::math::Transform transform;
            transform.read(in);
            if (!in) fail(Status::Format, label + ": truncated metadata");
            ValueLayout layout;
            const bool wanted = trees.empty() || std::find(trees.begin(), trees.end(), gd.gridName()) != trees.end() ||
                                std::find(trees.begin(), trees.end(), name) != trees.end();
            if (!wanted || gd.isInstance() || !knownTree(gd.gridType(), layout)) {
                layoutOut.unchecked.insert(gd.gridName());
                layoutOut.unchecked.insert(name);
                continue;
            }
            // Half floats: the descriptor's flag, and the grid's metadata once read, must agree.
            const auto halfMeta = meta.getMetadata<openvdb::BoolMetadata>(openvdb::GridBase::META_SAVE_HALF_FLOAT);
            if (halfMeta ? halfMeta->value() != gd.saveFloatAsHalf() : gd.saveFloatAsHalf())
                fail(Status::Format, label + ": its half-float flags disagree");
            GridWalker walker(in, uint64_t(gd.getEndPos()), label, layout, gd.saveFloatAsHalf(), compression);
            walker.walk();
            layoutOut.nodes[gd.gridName()] = walker.counted;
            layoutOut.nodes[name] = walker.counted;
        }
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {  // OpenVDB's own parsing of metadata and descriptors
        fail(Status::Format, where + "not a readable OpenVDB file: " + e.what());
    }
    return layoutOut;
}

}  // namespace lg
