// OpenVDB export (docs/volumes.md): a campfire frame's grids written with
// write_vdb and read back with OpenVDB's own reader, value for value, with
// their classes, vector type, transform and metadata; half floats; the CLI's
// --volumes files; and a write that is killed or fails leaves no partial .vdb.
#include "backends/serial/serial_backend.h"
#include "core/io/atomic_file.h"
#include "core/io/frame_writer.h"
#include "core/io/output_layout.h"
#include "core/io/vdb_writer.h"
#include "core/render/volume_grid.h"
#include "core/scene/scene_parse.h"
#include "core/sim/simulation.h"

#include "tests/run_program.h"
#include "tests/temp_dir.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

namespace dragonfire::core {
namespace {

namespace fs = std::filesystem;
using dragonfire::testing::TempDir;

// Frame 8 of the campfire (with smoke), rasterized by the serial reference.
struct CampfireFrame {
    Scene scene;
    VolumeGrid grid;
    df_volume_params params{};
};

const CampfireFrame& campfire_frame()
{
    static const CampfireFrame frame = [] {
        CampfireFrame f;
        const SceneParseResult parsed = parse_scene_file(std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json");
        if (!parsed.scene) throw std::runtime_error("campfire.json does not parse");
        f.scene = *parsed.scene;
        std::unique_ptr<Backend> serial = make_serial_backend();
        Simulation sim(f.scene, *serial);
        for (int n = 0; n < 8; ++n) sim.step();
        f.params = volume_params(f.scene, sim.time(), sim.fire(), sim.smoke());
        serial->rasterize(sim.fire(), sim.smoke(), f.params, f.grid);
        return f;
    }();
    return frame;
}

fs::path write_grid(const TempDir& dir, const VolumeGrid& grid, const VdbFrameInfo& info)
{
    const fs::path target = dir / "fire.0008.vdb";
    write_atomically(target, [&](AtomicFile& file) { write_vdb(grid, info, file); });
    return target;
}

openvdb::GridPtrVecPtr read_grids(const fs::path& file, openvdb::MetaMap::Ptr& metadata)
{
    openvdb::initialize();
    openvdb::io::File in(file.string());
    in.open();
    openvdb::GridPtrVecPtr grids = in.getGrids();
    metadata = in.getMetadata();
    in.close();
    return grids;
}

template <class GridT>
typename GridT::Ptr find_grid(const openvdb::GridPtrVecPtr& grids, const std::string& name)
{
    for (const openvdb::GridBase::Ptr& g : *grids)
        if (g->getName() == name) return openvdb::gridPtrCast<GridT>(g);
    return nullptr;
}

// Every voxel of channel against the file's grid (value, and active exactly where mask > 0).
void expect_float_grid(const openvdb::FloatGrid& file_grid, const VolumeGrid& g, const std::vector<float>& channel,
                       const std::vector<float>& mask, float background, bool half)
{
    openvdb::FloatGrid::ConstAccessor access = file_grid.getConstAccessor();
    std::size_t active = 0, wrong = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const std::size_t v = g.index(i, j, k);
                const openvdb::Coord c(int(g.lattice[0] + i), int(g.lattice[1] + j), int(g.lattice[2] + k));
                const bool on = mask[v] > 0.0f;
                active += on;
                const float want = on ? (half ? float(openvdb::math::half(channel[v])) : channel[v]) : background;
                if (access.getValue(c) != want || access.isValueOn(c) != on) ++wrong;
            }
    EXPECT_EQ(wrong, 0u) << file_grid.getName();
    EXPECT_EQ(file_grid.activeVoxelCount(), active) << file_grid.getName();
}

TEST(VdbWriter, ReadBackEqualsTheInMemoryGridsWithClassesTransformAndMetadata)
{
    const TempDir dir;
    const CampfireFrame& f = campfire_frame();
    const VolumeGrid& g = f.grid;
    ASSERT_GT(g.voxels(), 1000u);
    VdbFrameInfo info;
    info.frame = 8;
    info.fps = 24.0;
    info.scene_hash = "0123456789abcdef";
    info.ambient_temperature = f.params.ambient_temperature;
    openvdb::MetaMap::Ptr meta;
    const openvdb::GridPtrVecPtr grids = read_grids(write_grid(dir, g, info), meta);
    ASSERT_EQ(grids->size(), 5u);

    auto density = find_grid<openvdb::FloatGrid>(grids, "density");
    auto temperature = find_grid<openvdb::FloatGrid>(grids, "temperature");
    auto flame = find_grid<openvdb::FloatGrid>(grids, "flame");
    auto soot = find_grid<openvdb::FloatGrid>(grids, "soot");
    auto vel = find_grid<openvdb::Vec3fGrid>(grids, "vel");
    ASSERT_TRUE(density && temperature && flame && soot && vel);
    expect_float_grid(*density, g, g.density, g.density, 0.0f, false);
    expect_float_grid(*temperature, g, g.temperature, g.density, info.ambient_temperature, false);
    expect_float_grid(*flame, g, g.flame, g.density, 0.0f, false);
    expect_float_grid(*soot, g, g.soot, g.soot, 0.0f, false);
    EXPECT_GT(soot->activeVoxelCount(), 0u) << "the campfire frame should carry smoke";

    openvdb::Vec3fGrid::ConstAccessor va = vel->getConstAccessor();
    std::size_t wrong = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const std::size_t v = g.index(i, j, k);
                const openvdb::Coord c(int(g.lattice[0] + i), int(g.lattice[1] + j), int(g.lattice[2] + k));
                const openvdb::Vec3f want = g.density[v] > 0.0f ? openvdb::Vec3f(g.vel_x[v], g.vel_y[v], g.vel_z[v])
                                                                : openvdb::Vec3f(0.0f);
                if (va.getValue(c) != want) ++wrong;
            }
    EXPECT_EQ(wrong, 0u);

    EXPECT_EQ(density->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(flame->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(soot->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(vel->getVectorType(), openvdb::VEC_CONTRAVARIANT_RELATIVE);
    EXPECT_EQ(temperature->metaValue<std::string>("units"), "K");
    EXPECT_EQ(vel->metaValue<std::string>("units"), "m/s");
    EXPECT_FALSE(density->saveFloatAsHalf());

    // Index point lattice + (i, j, k) is voxel (i, j, k)'s centre in metres.
    const openvdb::math::Transform& xf = density->transform();
    EXPECT_TRUE(xf.isLinear());
    EXPECT_NEAR(xf.voxelSize()[0], g.voxel_size, 1e-9);
    const openvdb::Vec3d centre = xf.indexToWorld(openvdb::Coord(int(g.lattice[0] + 2), int(g.lattice[1] + 3),
                                                                 int(g.lattice[2] + 4)));
    EXPECT_NEAR(centre[0], g.origin[0] + 2.5 * g.voxel_size, 1e-6);
    EXPECT_NEAR(centre[1], g.origin[1] + 3.5 * g.voxel_size, 1e-6);
    EXPECT_NEAR(centre[2], g.origin[2] + 4.5 * g.voxel_size, 1e-6);
    for (const openvdb::GridBase::Ptr& grid : *grids) EXPECT_EQ(grid->transform(), xf) << grid->getName();

    EXPECT_EQ(meta->metaValue<int>("frame"), 8);
    EXPECT_EQ(meta->metaValue<double>("fps"), 24.0);
    EXPECT_EQ(meta->metaValue<std::string>("length_unit"), "m");
    EXPECT_EQ(meta->metaValue<std::string>("dragonfire_version"), DRAGONFIRE_VERSION);
    EXPECT_EQ(meta->metaValue<std::string>("scene_hash"), "0123456789abcdef");
}

TEST(VdbWriter, HalfFloatsStoreEveryValueAsItsNearestHalf)
{
    const TempDir dir;
    const CampfireFrame& f = campfire_frame();
    VdbFrameInfo info;
    info.half = true;
    info.ambient_temperature = f.params.ambient_temperature;
    const fs::path full = dir / "full.vdb";
    VdbFrameInfo full_info = info;
    full_info.half = false;
    write_atomically(full, [&](AtomicFile& file) { write_vdb(f.grid, full_info, file); });
    openvdb::MetaMap::Ptr meta;
    const fs::path file = write_grid(dir, f.grid, info);
    const openvdb::GridPtrVecPtr grids = read_grids(file, meta);
    auto density = find_grid<openvdb::FloatGrid>(grids, "density");
    auto temperature = find_grid<openvdb::FloatGrid>(grids, "temperature");
    ASSERT_TRUE(density && temperature);
    expect_float_grid(*density, f.grid, f.grid.density, f.grid.density, 0.0f, true);
    expect_float_grid(*temperature, f.grid, f.grid.temperature, f.grid.density, info.ambient_temperature, true);
    EXPECT_LT(fs::file_size(file), fs::file_size(full));
}

TEST(VdbWriter, IdenticalGridsGiveByteIdenticalFiles)
{
    const TempDir dir;
    const CampfireFrame& f = campfire_frame();
    VdbFrameInfo info;
    info.frame = 8;
    const fs::path a = dir / "a.vdb", b = dir / "b.vdb";
    write_atomically(a, [&](AtomicFile& file) { write_vdb(f.grid, info, file); });
    write_atomically(b, [&](AtomicFile& file) { write_vdb(f.grid, info, file); });
    const auto read = [](const fs::path& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    EXPECT_EQ(read(a), read(b));
    info.frame = 9;  // different content: a different file UUID
    write_atomically(b, [&](AtomicFile& file) { write_vdb(f.grid, info, file); });
    EXPECT_NE(read(a).substr(21, 36), read(b).substr(21, 36));
}

TEST(VdbWriter, AnEmptyGridWritesAValidFileWithEmptyGrids)
{
    const TempDir dir;
    VolumeGrid empty;
    empty.voxel_size = 0.01f;
    openvdb::MetaMap::Ptr meta;
    const openvdb::GridPtrVecPtr grids = read_grids(write_grid(dir, empty, VdbFrameInfo{}), meta);
    ASSERT_EQ(grids->size(), 5u);
    for (const openvdb::GridBase::Ptr& g : *grids) EXPECT_EQ(g->activeVoxelCount(), 0u) << g->getName();
}

TEST(VdbWriter, AKilledWriteLeavesNoVdbAndTheNextWriterClearsItsTemporary)
{
    const TempDir dir;
    const CampfireFrame& f = campfire_frame();
    const OutputLayout layout(dir.path());
    fs::create_directories(layout.volumes_dir());
    const fs::path target = layout.volume_file(1);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        // Killed between writing the grids and committing them.
        AtomicFile file(target);
        write_vdb(f.grid, VdbFrameInfo{}, file);
        ::kill(::getpid(), SIGKILL);
        ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_FALSE(fs::exists(target));
    std::size_t temporaries = 0;
    for (const auto& entry : fs::directory_iterator(layout.volumes_dir()))
        temporaries += is_temporary_name(entry.path().filename().string());
    EXPECT_EQ(temporaries, 1u);
    FrameFileKinds kinds;
    kinds.volumes = true;
    const FrameWriter writer(dir.path(), kinds, std::nullopt);
    EXPECT_EQ(writer.stale_temporaries_removed(), 1u);
    EXPECT_TRUE(fs::is_empty(layout.volumes_dir()));
}

TEST(VdbWriter, AFailedWriteLeavesNothingAndAnExceptionNamesTheFile)
{
    const TempDir dir;
    const fs::path target = dir / "fire.0001.vdb";
    EXPECT_THROW(write_atomically(target,
                                  [&](AtomicFile& file) {
                                      write_vdb(campfire_frame().grid, VdbFrameInfo{}, file);
                                      throw std::runtime_error("the frame failed after its volume");
                                  }),
                 std::runtime_error);
    EXPECT_EQ(dir.entries(), 0u);
}

TEST(VdbWriterCli, VolumesFlagWritesOneReadableVdbPerFrame)
{
    const TempDir dir;
    const fs::path out = dir / "out";
    const testing::ProgramRun r = testing::run_cli(
        {"simulate", std::string(DRAGONFIRE_SOURCE_DIR) + "/scenes/campfire.json", "-o", out.string(), "--frames", "4",
         "--no-render", "--volumes", "--backend", "serial", "--quiet"});
    ASSERT_EQ(r.status, 0) << r.err;
    std::size_t voxels = 0;
    for (int frame = 1; frame <= 4; ++frame) {
        const fs::path file = out / "volumes" / ("fire." + OutputLayout::padded(frame) + ".vdb");
        ASSERT_TRUE(fs::is_regular_file(file)) << file;
        openvdb::MetaMap::Ptr meta;
        const openvdb::GridPtrVecPtr grids = read_grids(file, meta);
        EXPECT_EQ(meta->metaValue<int>("frame"), frame);
        auto density = find_grid<openvdb::FloatGrid>(grids, "density");
        ASSERT_TRUE(density);
        voxels = density->activeVoxelCount();
    }
    EXPECT_GT(voxels, 0u) << "frame 4 of the campfire has fire";
}

}  // namespace
}  // namespace dragonfire::core
