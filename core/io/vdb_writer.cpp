#include "core/io/vdb_writer.h"

#include <openvdb/io/Archive.h>
#include <openvdb/openvdb.h>

#include <cstdint>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace dragonfire::core {

namespace {

// io::File writes to a path it opens itself; this archive writes the same
// seekable file format to a stream, so the bytes can go through AtomicFile's
// descriptor (no second open of the temporary by name).
class StreamArchive final : public openvdb::io::Archive {
public:
    void write_seekable(std::ostream& os, const openvdb::GridCPtrVec& grids, const openvdb::MetaMap& metadata) const
    {
        Archive::write(os, grids, /*seekable=*/true, metadata);
    }
};

// OpenVDB's header carries a random UUID (36 characters after the magic
// number, the three version numbers and the offsets flag). It is replaced by
// one hashed from the rest of the file, so identical frames give identical
// bytes, as every other output does, and different ones still differ.
constexpr std::size_t kUuidOffset = 8 + 4 + 4 + 4 + 1;
constexpr std::size_t kUuidLength = 36;

std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash)
{
    for (unsigned char c : bytes) hash = (hash ^ c) * 0x100000001b3ull;
    return hash;
}

void make_uuid_deterministic(std::string& bytes)
{
    if (bytes.size() < kUuidOffset + kUuidLength) return;
    std::string_view uuid(bytes.data() + kUuidOffset, kUuidLength);
    if (uuid[8] != '-' || uuid[13] != '-' || uuid[18] != '-' || uuid[23] != '-') return;  // not the layout we know
    const std::string_view rest(bytes.data() + kUuidOffset + kUuidLength, bytes.size() - kUuidOffset - kUuidLength);
    const std::uint64_t words[2] = {fnv1a(rest, 0xcbf29ce484222325ull), fnv1a(rest, 0x84222325cbf29ce4ull)};
    char hex[33];
    std::snprintf(hex, sizeof hex, "%016llx%016llx", static_cast<unsigned long long>(words[0]),
                  static_cast<unsigned long long>(words[1]));
    const std::string text = std::string(hex, 8) + "-" + std::string(hex + 8, 4) + "-" + std::string(hex + 12, 4) +
                             "-" + std::string(hex + 16, 4) + "-" + std::string(hex + 20, 12);
    bytes.replace(kUuidOffset, kUuidLength, text);
}

void initialize_openvdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::math::Transform::Ptr voxel_transform(const VolumeGrid& grid)
{
    const double h = grid.voxel_size;
    openvdb::math::Transform::Ptr transform = openvdb::math::Transform::createLinearTransform(h);
    transform->postTranslate(openvdb::Vec3d(0.5 * h, 0.5 * h, 0.5 * h));
    return transform;
}

openvdb::Coord coord_of(const VolumeGrid& grid, int i, int j, int k)
{
    return openvdb::Coord(static_cast<openvdb::Int32>(grid.lattice[0] + i),
                          static_cast<openvdb::Int32>(grid.lattice[1] + j),
                          static_cast<openvdb::Int32>(grid.lattice[2] + k));
}

// A float grid of channel, active where mask > 0.
openvdb::FloatGrid::Ptr float_grid(const VolumeGrid& grid, const std::vector<float>& channel,
                                   const std::vector<float>& mask, float background, const char* name,
                                   const char* units, bool fog, bool half)
{
    openvdb::FloatGrid::Ptr out = openvdb::FloatGrid::create(background);
    out->setName(name);
    out->setTransform(voxel_transform(grid));
    if (fog) out->setGridClass(openvdb::GRID_FOG_VOLUME);
    out->setSaveFloatAsHalf(half);
    out->insertMeta("units", openvdb::StringMetadata(units));
    openvdb::FloatGrid::Accessor access = out->getAccessor();
    for (int k = 0; k < grid.nz; ++k)
        for (int j = 0; j < grid.ny; ++j)
            for (int i = 0; i < grid.nx; ++i) {
                const std::size_t v = grid.index(i, j, k);
                if (mask[v] > 0.0f) access.setValue(coord_of(grid, i, j, k), channel[v]);
            }
    out->pruneGrid(0.0f);
    return out;
}

openvdb::Vec3fGrid::Ptr velocity_grid(const VolumeGrid& grid)
{
    openvdb::Vec3fGrid::Ptr out = openvdb::Vec3fGrid::create(openvdb::Vec3f(0.0f));
    out->setName("vel");
    out->setTransform(voxel_transform(grid));
    out->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    out->insertMeta("units", openvdb::StringMetadata("m/s"));
    openvdb::Vec3fGrid::Accessor access = out->getAccessor();
    for (int k = 0; k < grid.nz; ++k)
        for (int j = 0; j < grid.ny; ++j)
            for (int i = 0; i < grid.nx; ++i) {
                const std::size_t v = grid.index(i, j, k);
                if (grid.density[v] > 0.0f)
                    access.setValue(coord_of(grid, i, j, k),
                                    openvdb::Vec3f(grid.vel_x[v], grid.vel_y[v], grid.vel_z[v]));
            }
    out->pruneGrid(0.0f);
    return out;
}

}  // namespace

void write_vdb(const VolumeGrid& grid, const VdbFrameInfo& info, AtomicFile& file)
{
    initialize_openvdb();
    std::string bytes;
    try {
        openvdb::GridCPtrVec grids;
        grids.push_back(float_grid(grid, grid.density, grid.density, 0.0f, "density", "particles per voxel", true,
                                   info.half));
        grids.push_back(float_grid(grid, grid.temperature, grid.density, info.ambient_temperature, "temperature", "K",
                                   false, info.half));
        grids.push_back(float_grid(grid, grid.flame, grid.density, 0.0f, "flame", "", true, info.half));
        grids.push_back(float_grid(grid, grid.soot, grid.soot, 0.0f, "soot", "", true, info.half));
        grids.push_back(velocity_grid(grid));

        openvdb::MetaMap metadata;
        metadata.insertMeta("length_unit", openvdb::StringMetadata("m"));
        metadata.insertMeta("frame", openvdb::Int32Metadata(info.frame));
        metadata.insertMeta("fps", openvdb::DoubleMetadata(info.fps));
        metadata.insertMeta("dragonfire_version", openvdb::StringMetadata(DRAGONFIRE_VERSION));
        if (!info.scene_hash.empty()) metadata.insertMeta("scene_hash", openvdb::StringMetadata(info.scene_hash));
        metadata.insertMeta("voxel_size", openvdb::DoubleMetadata(grid.voxel_size));

        std::ostringstream stream(std::ios_base::out | std::ios_base::binary);
        StreamArchive().write_seekable(stream, grids, metadata);
        if (!stream) throw std::runtime_error("the stream failed");
        bytes = std::move(stream).str();
        make_uuid_deterministic(bytes);
    } catch (const openvdb::Exception& error) {
        throw std::runtime_error("cannot write " + file.target().string() + ": OpenVDB: " + error.what());
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& error) {
        throw std::runtime_error("cannot write " + file.target().string() + ": " + error.what());
    }
    file.write(bytes);
}

}  // namespace dragonfire::core
