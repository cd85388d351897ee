#include "backends/opencl/opencl_backend.h"

#include "backends/opencl/cl_api.h"
#include "backends/opencl/cl_devices.h"
#include "backends/opencl/compact_table.h"
#include "backends/opencl/embedded_kernels.h"
#include "backends/opencl/host_threads.h"
#include "backends/splat_accumulate.h"
#include "kernels/df_types.h"
#include "kernels/df_integrate.h"
#include "kernels/df_volume.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstring>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <thread>
#include <tuple>

namespace dragonfire::core {
namespace {

// Buffers ------------------------------------------------------------------

// A device buffer that persists across calls and grows geometrically, so a
// run of steps with similar sizes allocates once.
struct DeviceArray {
    ClMem mem;
    std::size_t capacity = 0;  // bytes
};

// Splat tiling (see splat.cl): tile edge in pixels, particles per binning block.
constexpr std::size_t kSplatTile = 32;
constexpr std::size_t kSplatBlock = 4096;
// Work-items per work-group of fire_loops.cl's kernels (each work-item loops
// over a group of candidates).
constexpr std::size_t kFireLoopGroup = 1;

// Host arrays wrapped as buffers (CL_MEM_USE_HOST_PTR) on devices that share
// host memory: kernels read and write them in place, nothing is copied (PoCL
// keeps the host pointer as the buffer's storage, aligned or not). The views
// live for one operation; the destructor drains the queue, so no command still
// uses host memory once they are gone, even when an error cut the operation short.
class HostViews {
public:
    static constexpr int kMax = 9;
    HostViews(cl_context context, cl_command_queue queue) : context_(context), queue_(queue) {}
    HostViews(const HostViews&) = delete;
    HostViews& operator=(const HostViews&) = delete;
    ~HostViews()
    {
        if (count_ > 0 && !drained_) clFinish(queue_);
    }

    cl_mem add(void* host, std::size_t bytes, cl_mem_flags access)
    {
        if (count_ == kMax) throw BackendError("OpenCL: more than 9 host views in one operation (internal error)");
        bytes = std::max<std::size_t>(bytes, 4);
        cl_int err = CL_SUCCESS;
        cl_mem mem = clCreateBuffer(context_, access | CL_MEM_USE_HOST_PTR, bytes, host, &err);
        cl_check(err, "clCreateBuffer (CL_MEM_USE_HOST_PTR)");
        views_[count_].reset(mem);
        bytes_[count_++] = bytes;
        return mem;
    }
    // Makes the kernels' writes visible to the host: each view mapped for
    // reading (which brings the host memory up to date) and unmapped, all
    // queued behind the kernels, then one wait for the lot.
    void synchronize()
    {
        void* mapped[kMax] = {};
        for (int i = 0; i < count_; ++i) {
            cl_int err = CL_SUCCESS;
            mapped[i] = clEnqueueMapBuffer(queue_, views_[i].get(), CL_FALSE, CL_MAP_READ, 0, bytes_[i], 0, nullptr,
                                           nullptr, &err);
            cl_check(err, "clEnqueueMapBuffer (host view)");
        }
        for (int i = 0; i < count_; ++i)
            cl_check(clEnqueueUnmapMemObject(queue_, views_[i].get(), mapped[i], 0, nullptr, nullptr),
                     "clEnqueueUnmapMemObject (host view)");
        cl_check(clFinish(queue_), "clFinish (host views)");
        drained_ = true;
    }

private:
    cl_context context_;
    cl_command_queue queue_;
    ClMem views_[kMax];
    std::size_t bytes_[kMax] = {};
    int count_ = 0;
    bool drained_ = false;
};

// The device compiler's log on one line ("a | b"), cut after kBuildLogBytes:
// the first diagnostics are the ones that matter, and an error stays one line.
constexpr std::size_t kBuildLogBytes = 2000;

std::string build_log_line(const std::string& log)
{
    std::string line;
    std::size_t start = 0;
    while (start < log.size() && line.size() < kBuildLogBytes) {
        std::size_t end = log.find_first_of("\r\n", start);
        if (end == std::string::npos) end = log.size();
        const std::size_t first = log.find_first_not_of(" \t", start);
        if (first < end) line += (line.empty() ? "" : " | ") + log.substr(first, end - first);
        start = end + 1;
    }
    for (char& c : line)
        if (c == '\t') c = ' ';
    const bool cut = start < log.size() || line.size() > kBuildLogBytes;
    if (line.size() > kBuildLogBytes) line.resize(kBuildLogBytes);
    if (cut) line += " ...";
    return line.empty() ? std::string("(empty)") : line;
}

std::size_t round_up(std::size_t n, std::size_t multiple) { return (n + multiple - 1) / multiple * multiple; }

// Largest power of two <= limit, capped at 256 (PoCL wants >= 8, GPUs 64-256).
std::size_t group_size_for(std::size_t limit)
{
    std::size_t size = 1;
    while (size * 2 <= std::min<std::size_t>(limit, 256)) size *= 2;
    return size;
}

class OpenCLBackendImpl final : public OpenCLBackend {
public:
    explicit OpenCLBackendImpl(const BackendOptions& options);

    std::string name() const override { return "opencl"; }
    std::string description() const override;
    void integrate(const PointArrays& points, const df_integrate_params& params,
                   std::span<const df_wind> winds) override;
    void generate_fire(const FireRequest& request, FireParticles& out) override;
    void splat(const FireParticles& particles, const df_render_params& params, Image& image) override;
    void rasterize(const FireParticles& fire, const SmokeParticles& smoke, const df_volume_params& params,
                   VolumeGrid& grid) override;
    void march(const VolumeMedium& medium, const df_render_params& params, Image& image) override;
    void for_each_block(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body) override;
    std::uint64_t take_transfer_bytes() override { return std::exchange(transfer_bytes_, 0); }

    std::uint64_t buffer_allocations() const override { return allocations_; }
    std::uint64_t buffer_bytes() const override;
    void build_source(const std::string& file, const std::string& source) const override
    {
        build(file, source, "");
    }
    void set_splat_by_tiles(bool tiles) override { splat_tiles_ = tiles; }
    bool splat_by_tiles() const override { return splat_tiles_; }
    void set_fire_by_loops(bool loops) override { fire_loops_ = loops; }
    bool fire_by_loops() const override { return fire_loops_; }
    void set_host_views(bool views) override { host_views_ = views && device_.unified_memory; }
    bool host_views() const override { return host_views_; }

private:
    ClProgram build(const std::string& file, const std::string& source, const std::string& defines) const;
    ClProgram build_embedded(std::string_view file, const std::string& defines) const;
    ClKernel kernel(const ClProgram& program, const char* name) const;

    // Makes array hold at least bytes (contents are not kept when it grows).
    cl_mem reserve(DeviceArray& array, std::size_t bytes);
    void upload(DeviceArray& array, const void* host, std::size_t bytes);
    void download(DeviceArray& array, void* host, std::size_t bytes);
    // Several arrays with one wait: queued reads, the last one blocking (the
    // queue is in order), instead of a blocking round trip per array.
    void download_all(DeviceArray* arrays, void* const* hosts, int count, std::size_t bytes);
    void launch(const ClKernel& k, std::size_t global, std::size_t local, const char* what);
    // offset[i] = count[0] + ... + count[i - 1] for i <= n, on the device.
    void exclusive_scan(DeviceArray& count, DeviceArray& offset, std::size_t n);
    void zero(DeviceArray& array, std::size_t bytes);
    void place_fire_by_items(std::size_t groups, std::size_t slots);
    void write_fire_by_items(cl_uint accepted, std::size_t slots, const cl_mem* columns);
    void place_fire_by_loops(std::size_t groups);
    void write_fire_by_loops(std::size_t groups, cl_uint table_floats, const cl_mem* columns);
    // particles: x y z temperature age, and vx vy vz with passes (render.passes).
    void splat_with_atomics(const cl_mem* particles, std::size_t n, const df_render_params& params,
                            const Image::Request& request);
    void splat_with_tiles(const cl_mem* particles, std::size_t n, const df_render_params& params,
                          const Image::Request& request);
    void finish_splat_passes(std::size_t pixels, Image& image);

    template <typename T>
    void arg(const ClKernel& k, cl_uint index, const T& value)
    {
        cl_check(clSetKernelArg(k.get(), index, sizeof(T), &value), "clSetKernelArg");
    }
    // Arguments first ... first + 4: this call's fire inputs (fire_in_).
    void fire_input_args(const ClKernel& k, cl_uint first)
    {
        for (cl_uint i = 0; i < 5; ++i) arg(k, first + i, fire_in_[i]);
    }
    void arg(const ClKernel& k, cl_uint index, const DeviceArray& array)
    {
        cl_mem mem = array.mem.get();
        cl_check(clSetKernelArg(k.get(), index, sizeof(cl_mem), &mem), "clSetKernelArg");
    }
    // Every argument of k, in order.
    template <typename... Values>
    void args(const ClKernel& k, const Values&... values)
    {
        args_from(k, 0, values...);
    }
    // Arguments first, first + 1, ... of k.
    template <typename... Values>
    void args_from(const ClKernel& k, cl_uint first, const Values&... values)
    {
        cl_uint index = first;
        (arg(k, index++, values), ...);
    }
    // Arguments 0 ... 7 of a splat kernel: the particle columns x y z
    // temperature age vx vy vz.
    void splat_particle_args(const ClKernel& k, const cl_mem* particles)
    {
        for (cl_uint i = 0; i < 8; ++i) arg(k, i, particles[i]);
    }

    ClDeviceInfo device_;
    bool relaxed_math_ = false;
    std::size_t max_constant_bytes_ = 0;
    ClContext context_;
    ClQueue queue_;

    // One integrate program per (wind-field count, buoyancy form, integrator,
    // flow noise on), built on first use: each is a build-time constant of the kernel.
    struct IntegrateProgram {
        ClProgram program;
        ClKernel kernel;
        std::size_t group = 64;
    };
    using IntegrateVariant = std::tuple<int, int, int, bool>;
    const IntegrateProgram& integrate_program(int wind_count, int buoyancy_form = DF_BUOYANCY_THESIS,
                                              int integrator = DF_INTEGRATOR_EULER, bool flow_noise = false);
    std::map<IntegrateVariant, IntegrateProgram> integrate_programs_;
    // One fire_loops.cl program per fire form (spline flags), built on first use.
    struct FireLoopProgram {
        ClProgram program;
        ClKernel place, write;
    };
    const FireLoopProgram& fire_loop_program(df_u32 form);
    std::map<df_u32, FireLoopProgram> fire_loop_programs_;
    ClProgram fire_program_, splat_program_, scan_program_;
    ClKernel scan_;
    ClKernel fire_places_, fire_ranks_, fire_scatter_, fire_particles_;
    ClKernel splat_particles_, splat_finish_;
    ClKernel splat_tile_ranges_, splat_tile_count_, splat_tile_fill_, splat_tiles_kernel_;
    ClKernel splat_particles_passes_, splat_tiles_passes_;
    std::size_t fire_group_ = 256;
    std::size_t splat_group_ = 64;
    std::size_t ranks_group_ = 64;
    std::size_t tile_group_ = 4;
    // Splat by tiles with plain adds (CPU devices) or by global atomics (GPUs); see splat.cl.
    bool splat_tiles_ = true;
    // Fire by loops per candidate group (CPU devices) or by work-item per candidate (GPUs).
    bool fire_loops_ = true;
    cl_uint fire_lanes_ = 8;  // fire_loops.cl's vector lanes
    // Kernels use the host's arrays in place (devices that share host memory).
    bool host_views_ = false;

    // Points: positions, temperature and age in and out; velocities and ids in.
    // Packed: x y z temperature age vx vy vz (count floats each), then spline
    // ids and point ids (count each); host staging copies alongside.
    DeviceArray point_floats_, point_ids_;
    std::vector<float> point_floats_host_;
    std::vector<df_u32> point_ids_host_;
    DeviceArray winds_;
    // Fire: inputs, per-candidate slots, per-group counts/offsets, output;
    // fire_in_ are this call's inputs (host views or the copies), in
    // fire_splines_ ... fire_profiles_ order.
    cl_mem fire_in_[5] = {};
    DeviceArray fire_splines_, fire_group_spline_, fire_group_first_, fire_tables_, fire_profiles_;
    DeviceArray fire_set_bits_;  // fire_loops.cl's df_compact_flags table
    // Per slot a flag and a rank; per output particle its slot, then x y z
    // temperature age vx vy vz and the 64-bit id.
    DeviceArray fire_accepted_, fire_rank_, fire_group_count_, fire_offset_, fire_index_, fire_out_[8], fire_out_id_;
    std::vector<df_u32> group_spline_host_, group_first_host_, fire_forms_;
    // Splat: particles in (x y z temperature age vx vy vz), fixed-point sums,
    // RGBA out; with passes the 64-bit pass sums, read back with the counts.
    DeviceArray splat_particle_[8], splat_sums_, splat_rgba_, splat_pass_sums_;
    std::vector<float> splat_no_velocity_;  // zeros for particles without velocities
    std::vector<df_u32> splat_counts_host_;
    std::vector<df_splat_u64> splat_pass_sums_host_;
    DeviceArray splat_range_, splat_tile_count_buffer_, splat_tile_offset_, splat_tile_cursor_, splat_tile_list_;

    // Volumes: fire columns x y z temperature vx vy vz, smoke x y z density,
    // the per-voxel sums and their host copy (volume.cl).
    ClProgram volume_program_;
    ClKernel volume_fire_, volume_soot_;
    std::size_t volume_group_ = 64;
    DeviceArray volume_fire_in_[7], volume_smoke_in_[4], volume_sums_;
    std::vector<df_i64> volume_sums_host_;
    // Ray marching (march.cl), built on first use: the medium, its bricks,
    // the pixels and their passes.
    ClProgram march_program_;
    ClKernel march_pixels_;
    std::size_t march_group_ = 64;
    DeviceArray march_fire_, march_soot_, march_bricks_, march_rgba_, march_passes_;
    std::vector<float> march_passes_host_;

    // The host's share of a frame runs on these: the caller and one helper per further core.
    HostThreads host_threads_{std::max(1u, std::thread::hardware_concurrency())};

    std::uint64_t transfer_bytes_ = 0;
    std::uint64_t allocations_ = 0;
};

// Construction and program builds -------------------------------------------

OpenCLBackendImpl::OpenCLBackendImpl(const BackendOptions& options)
    : device_(cl_select_device(cl_list_devices(), options.device)), relaxed_math_(options.relaxed_math)
{
    cl_int err = CL_SUCCESS;
    const cl_context_properties properties[] = {CL_CONTEXT_PLATFORM,
                                                reinterpret_cast<cl_context_properties>(device_.platform), 0};
    context_.reset(clCreateContext(properties, 1, &device_.device, nullptr, nullptr, &err));
    cl_check(err, ("clCreateContext for " + device_.name).c_str());
    queue_.reset(clCreateCommandQueue(context_.get(), device_.device, 0, &err));
    cl_check(err, ("clCreateCommandQueue for " + device_.name).c_str());

    cl_ulong constant_bytes = 0;
    clGetDeviceInfo(device_.device, CL_DEVICE_MAX_CONSTANT_BUFFER_SIZE, sizeof constant_bytes, &constant_bytes, nullptr);
    max_constant_bytes_ = static_cast<std::size_t>(constant_bytes);
    std::size_t max_group = 1;
    clGetDeviceInfo(device_.device, CL_DEVICE_MAX_WORK_GROUP_SIZE, sizeof max_group, &max_group, nullptr);
    fire_group_ = group_size_for(max_group);
    splat_tiles_ = !(device_.type & CL_DEVICE_TYPE_GPU);
    fire_loops_ = !(device_.type & CL_DEVICE_TYPE_GPU);
    // fire_loops.cl's loops run as many lanes as the device's float vectors
    // hold (8 with AVX2, 16 with AVX-512): 16 lanes on AVX2 ran slower.
    cl_uint lanes = 0;
    clGetDeviceInfo(device_.device, CL_DEVICE_NATIVE_VECTOR_WIDTH_FLOAT, sizeof lanes, &lanes, nullptr);
    fire_lanes_ = std::clamp<cl_uint>(lanes, 4, 16);
    while (fire_lanes_ & (fire_lanes_ - 1)) fire_lanes_ &= fire_lanes_ - 1;  // a power of two, as clang asks
    host_views_ = device_.unified_memory;

    integrate_program(0);  // fail early if the kernels do not build here
    fire_program_ = build_embedded("fire.cl", "-DDF_FIRE_GROUP=" + std::to_string(fire_group_));
    splat_program_ = build_embedded("splat.cl", "-DDF_SPLAT_TILE=" + std::to_string(kSplatTile) +
                                                    " -DDF_SPLAT_BLOCK=" + std::to_string(kSplatBlock));
    scan_program_ = build_embedded("scan.cl", "-DDF_SCAN_GROUP=" + std::to_string(fire_group_));
    scan_ = kernel(scan_program_, "df_exclusive_scan");
    fire_places_ = kernel(fire_program_, "df_fire_places");
    fire_ranks_ = kernel(fire_program_, "df_fire_group_ranks");
    fire_scatter_ = kernel(fire_program_, "df_fire_scatter");
    fire_particles_ = kernel(fire_program_, "df_fire_particles");
    if (fire_loops_) fire_loop_program(DF_FIRE_COHERENT | DF_FIRE_VELOCITY);  // the default form
    // df_compact_flags' table, for fire by loops (set_fire_by_loops can turn them on later).
    const std::array<std::uint8_t, 256 * 8> set_bits = compact_table();
    reserve(fire_set_bits_, set_bits.size());
    cl_check(clEnqueueWriteBuffer(queue_.get(), fire_set_bits_.mem.get(), CL_TRUE, 0, set_bits.size(), set_bits.data(),
                                  0, nullptr, nullptr),
             "clEnqueueWriteBuffer (fire compaction table)");  // blocking: set_bits ends here
    splat_particles_ = kernel(splat_program_, "df_splat_particles");
    splat_finish_ = kernel(splat_program_, "df_splat_finish_pixels");
    splat_tile_ranges_ = kernel(splat_program_, "df_splat_tile_ranges");
    splat_tile_count_ = kernel(splat_program_, "df_splat_tile_count");
    splat_tile_fill_ = kernel(splat_program_, "df_splat_tile_fill");
    splat_tiles_kernel_ = kernel(splat_program_, "df_splat_tiles");
    volume_program_ = build_embedded("volume.cl", "");
    volume_fire_ = kernel(volume_program_, "df_volume_fire");
    volume_soot_ = kernel(volume_program_, "df_volume_soot");
    splat_particles_passes_ = kernel(splat_program_, "df_splat_particles_passes");
    splat_tiles_passes_ = kernel(splat_program_, "df_splat_tiles_passes");

    auto kernel_group = [this](const ClKernel& k) {
        std::size_t limit = 1;
        clGetKernelWorkGroupInfo(k.get(), device_.device, CL_KERNEL_WORK_GROUP_SIZE, sizeof limit, &limit, nullptr);
        return group_size_for(limit);
    };
    // Few work-items (one per candidate group): small groups spread them over the compute units.
    ranks_group_ = std::min<std::size_t>(kernel_group(fire_ranks_), 8);
    splat_group_ = std::min({kernel_group(splat_particles_), kernel_group(splat_finish_),
                             kernel_group(splat_tile_ranges_), kernel_group(splat_particles_passes_)});
    // Few work-items (one per block or tile): small groups spread them over the compute units.
    volume_group_ = std::min(kernel_group(volume_fire_), kernel_group(volume_soot_));
    tile_group_ = std::min<std::size_t>(
        {kernel_group(splat_tile_count_), kernel_group(splat_tile_fill_), kernel_group(splat_tiles_kernel_),
         kernel_group(splat_tiles_passes_), 4});
    for (const ClKernel* k : {&fire_places_, &scan_, &fire_scatter_, &fire_particles_}) {
        if (kernel_group(*k) < fire_group_)
            throw BackendError("OpenCL: " + device_.name + " cannot run fire.cl's kernels with " +
                               std::to_string(fire_group_) + " work-items per group (" + kOpenCLAlternatives + ")");
    }
}

ClProgram OpenCLBackendImpl::build(const std::string& file, const std::string& source, const std::string& defines) const
{
    // Strict IEEE math by default so kernels round like the host reference;
    // correctly rounded divide and sqrt where the device offers them.
    std::string build_options = "-cl-std=CL1.2";
    if (device_.correctly_rounded_divide_sqrt) build_options += " -cl-fp32-correctly-rounded-divide-sqrt";
    if (relaxed_math_) build_options += " -cl-fast-relaxed-math";
    if (!defines.empty()) build_options += " " + defines;

    const char* text = source.c_str();
    const std::size_t length = source.size();
    cl_int err = CL_SUCCESS;
    ClProgram program(clCreateProgramWithSource(context_.get(), 1, &text, &length, &err));
    cl_check(err, ("clCreateProgramWithSource for " + file).c_str());
    err = clBuildProgram(program.get(), 1, &device_.device, build_options.c_str(), nullptr, nullptr);
    if (err != CL_SUCCESS) {
        std::size_t size = 0;
        clGetProgramBuildInfo(program.get(), device_.device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size);
        std::string log(size, '\0');
        if (size) clGetProgramBuildInfo(program.get(), device_.device, CL_PROGRAM_BUILD_LOG, size, log.data(), nullptr);
        log.resize(std::min(log.size(), log.find('\0')));
        throw BackendError("OpenCL: kernel source " + file + " failed to build for " + device_.name + " (" +
                           cl_error_name(err) + ", options '" + build_options + "'); build log: " +
                           build_log_line(log) + " (" + kOpenCLAlternatives + ")");
    }
    return program;
}

ClProgram OpenCLBackendImpl::build_embedded(std::string_view file, const std::string& defines) const
{
    for (const EmbeddedKernel& k : embedded_kernels())
        if (file == k.file) return build(std::string(file), k.source, defines);
    throw BackendError("OpenCL: kernel source " + std::string(file) + " is not embedded in this build (" +
                       kOpenCLAlternatives + ")");
}

ClKernel OpenCLBackendImpl::kernel(const ClProgram& program, const char* name) const
{
    cl_int err = CL_SUCCESS;
    ClKernel k(clCreateKernel(program.get(), name, &err));
    cl_check(err, (std::string("clCreateKernel ") + name).c_str());
    return k;
}

std::string OpenCLBackendImpl::description() const
{
    return device_.name + " (" + cl_device_type_name(device_.type) + ", " + device_.platform_name + ", " +
           std::to_string(device_.compute_units) + " compute units" + (relaxed_math_ ? ", relaxed math" : "") + ")";
}

// Buffers and transfers -------------------------------------------------------

cl_mem OpenCLBackendImpl::reserve(DeviceArray& array, std::size_t bytes)
{
    bytes = std::max<std::size_t>(bytes, 4);
    if (array.mem && array.capacity >= bytes) return array.mem.get();
    const std::size_t capacity = std::max({bytes, array.capacity * 2, std::size_t{4096}});
    // On devices that share host memory (PoCL, integrated GPUs) ALLOC_HOST_PTR
    // makes mapping for reads copy-free; elsewhere the buffer lives in device memory.
    const cl_mem_flags flags = CL_MEM_READ_WRITE | (device_.unified_memory ? CL_MEM_ALLOC_HOST_PTR : 0);
    cl_int err = CL_SUCCESS;
    array.mem.reset();
    array.capacity = 0;
    array.mem.reset(clCreateBuffer(context_.get(), flags, capacity, nullptr, &err));
    if (err != CL_SUCCESS)
        throw BackendError("OpenCL: could not allocate a " + std::to_string(capacity) + "-byte buffer on " +
                           device_.name + ": " + cl_error_name(err) + " (" + kOpenCLAlternatives + ")");
    array.capacity = capacity;
    ++allocations_;
    return array.mem.get();
}

void OpenCLBackendImpl::upload(DeviceArray& array, const void* host, std::size_t bytes)
{
    reserve(array, bytes);
    if (bytes == 0) return;
    transfer_bytes_ += bytes;
    // Non-blocking: the queue copies while the host enqueues more; every
    // operation ends with a blocking read, before which host data stays put.
    // (A blocking map per array costs a round trip to PoCL's threads each.)
    cl_check(clEnqueueWriteBuffer(queue_.get(), array.mem.get(), CL_FALSE, 0, bytes, host, 0, nullptr, nullptr),
             "clEnqueueWriteBuffer");
}

void OpenCLBackendImpl::download(DeviceArray& array, void* host, std::size_t bytes)
{
    if (bytes == 0) return;
    transfer_bytes_ += bytes;
    if (device_.unified_memory) {
        cl_int err = CL_SUCCESS;
        void* p = clEnqueueMapBuffer(queue_.get(), array.mem.get(), CL_TRUE, CL_MAP_READ, 0, bytes, 0, nullptr, nullptr,
                                     &err);
        cl_check(err, "clEnqueueMapBuffer (download)");
        std::memcpy(host, p, bytes);
        cl_check(clEnqueueUnmapMemObject(queue_.get(), array.mem.get(), p, 0, nullptr, nullptr), "clEnqueueUnmapMemObject");
    } else {
        cl_check(clEnqueueReadBuffer(queue_.get(), array.mem.get(), CL_TRUE, 0, bytes, host, 0, nullptr, nullptr),
                 "clEnqueueReadBuffer");
    }
}

void OpenCLBackendImpl::download_all(DeviceArray* arrays, void* const* hosts, int count, std::size_t bytes)
{
    if (bytes == 0) return;
    for (int i = 0; i < count; ++i) {
        transfer_bytes_ += bytes;
        const cl_bool blocking = i + 1 == count ? CL_TRUE : CL_FALSE;
        cl_check(clEnqueueReadBuffer(queue_.get(), arrays[i].mem.get(), blocking, 0, bytes, hosts[i], 0, nullptr, nullptr),
                 "clEnqueueReadBuffer");
    }
}

void OpenCLBackendImpl::launch(const ClKernel& k, std::size_t global, std::size_t local, const char* what)
{
    if (global == 0) return;
    const std::size_t padded = round_up(global, local);
    const cl_int err = clEnqueueNDRangeKernel(queue_.get(), k.get(), 1, nullptr, &padded, &local, 0, nullptr, nullptr);
    cl_check(err, what);
}

std::uint64_t OpenCLBackendImpl::buffer_bytes() const
{
    std::uint64_t total = 0;
    auto add = [&total](const DeviceArray& a) { total += a.capacity; };
    for (const DeviceArray* a : {&point_floats_, &point_ids_, &winds_, &fire_splines_, &fire_group_spline_,
                                 &fire_group_first_, &fire_tables_, &fire_profiles_, &fire_set_bits_,
                                 &fire_accepted_, &fire_rank_,
                                 &fire_group_count_, &fire_index_,
                                 &fire_offset_, &splat_sums_, &splat_rgba_, &splat_range_, &splat_tile_count_buffer_,
                                 &splat_tile_offset_, &splat_tile_cursor_, &splat_tile_list_, &splat_pass_sums_})
        add(*a);
    for (const DeviceArray& a : fire_out_) add(a);
    add(fire_out_id_);
    for (const DeviceArray& a : splat_particle_) add(a);
    for (const DeviceArray& a : volume_fire_in_) add(a);
    for (const DeviceArray& a : volume_smoke_in_) add(a);
    add(volume_sums_);
    for (const DeviceArray* a : {&march_fire_, &march_soot_, &march_bricks_, &march_rgba_, &march_passes_}) add(*a);
    return total;
}

// Integrate -----------------------------------------------------------------

const OpenCLBackendImpl::IntegrateProgram& OpenCLBackendImpl::integrate_program(int wind_count, int buoyancy_form,
                                                                                 int integrator, bool flow_noise)
{
    const IntegrateVariant variant{wind_count, buoyancy_form, integrator, flow_noise};
    auto it = integrate_programs_.find(variant);
    if (it != integrate_programs_.end()) return it->second;
    IntegrateProgram p;
    p.program = build_embedded("integrate.cl", "-DDF_WIND_COUNT=" + std::to_string(wind_count) +
                                                   " -DDF_BUOYANCY_FORM=" + std::to_string(buoyancy_form) +
                                                   " -DDF_INTEGRATOR=" + std::to_string(integrator) +
                                                   " -DDF_FLOW_NOISE=" + (flow_noise ? "1" : "0"));
    p.kernel = kernel(p.program, "df_integrate_points");
    std::size_t limit = 1;
    clGetKernelWorkGroupInfo(p.kernel.get(), device_.device, CL_KERNEL_WORK_GROUP_SIZE, sizeof limit, &limit, nullptr);
    p.group = group_size_for(limit);
    return integrate_programs_.emplace(variant, std::move(p)).first->second;
}

void OpenCLBackendImpl::integrate(const PointArrays& p, const df_integrate_params& params,
                                  std::span<const df_wind> winds)
{
    if (p.count == 0) return;
    if (static_cast<std::size_t>(params.wind_count) > winds.size())
        throw BackendError("OpenCL integrate: params.wind_count (" + std::to_string(params.wind_count) +
                           ") exceeds the " + std::to_string(winds.size()) + " wind fields given");
    const std::size_t wind_bytes = winds.size() * sizeof(df_wind);
    if (wind_bytes > max_constant_bytes_)
        throw BackendError("OpenCL: " + std::to_string(winds.size()) + " wind fields need " +
                           std::to_string(wind_bytes) + " bytes of constant memory, " + device_.name + " has " +
                           std::to_string(max_constant_bytes_) + " (" + kOpenCLAlternatives + ")");
    if (p.count > 0xffffffffu) throw BackendError("OpenCL integrate: more than 2^32 points");

    const std::size_t bytes = p.count * sizeof(float);
    float* state[5] = {p.x, p.y, p.z, p.temperature, p.age};
    const float* velocity[3] = {p.vx, p.vy, p.vz};
    // Packed: the eight float arrays back to back, the two id arrays back to
    // back, so the call is two copies in and one out rather than ten and five
    // (each command is a round of PoCL's scheduler; a step has few points).
    point_floats_host_.resize(8 * p.count);
    point_ids_host_.resize(2 * p.count);
    for (int i = 0; i < 5; ++i) std::memcpy(point_floats_host_.data() + i * p.count, state[i], bytes);
    for (int i = 0; i < 3; ++i) std::memcpy(point_floats_host_.data() + (5 + i) * p.count, velocity[i], bytes);
    std::memcpy(point_ids_host_.data(), p.spline_id, bytes);
    std::memcpy(point_ids_host_.data() + p.count, p.point_id, bytes);
    upload(point_floats_, point_floats_host_.data(), 8 * bytes);
    upload(point_ids_, point_ids_host_.data(), 2 * bytes);
    upload(winds_, winds.data(), wind_bytes);

    const IntegrateProgram& program = integrate_program(params.wind_count, params.buoyancy_form, params.integrator,
                                                        params.flow_amplitude > 0.0f);
    const ClKernel& k = program.kernel;
    arg(k, 0, point_floats_);
    arg(k, 1, point_ids_);
    arg(k, 2, params);
    arg(k, 3, winds_);
    arg(k, 4, static_cast<cl_uint>(p.count));
    // One launch per substep: each reads what the previous one wrote on the device.
    for (int s = 0; s < params.substeps; ++s) {
        arg(k, 5, static_cast<cl_uint>(s));
        launch(k, p.count, program.group, "clEnqueueNDRangeKernel df_integrate_points");
    }
    // The five state arrays lead the pack: one read, then unpacked.
    void* const pack[1] = {point_floats_host_.data()};
    download_all(&point_floats_, pack, 1, 5 * bytes);
    for (int i = 0; i < 5; ++i) std::memcpy(state[i], point_floats_host_.data() + i * p.count, bytes);
}

// Fire particles ----------------------------------------------------------------

void OpenCLBackendImpl::generate_fire(const FireRequest& request, FireParticles& out)
{
    // One work-group (or, by loops, one work-item) per fire_group_ candidates
    // of one spline: a table that maps groups to (spline, first candidate),
    // padded per spline.
    group_spline_host_.clear();
    group_first_host_.clear();
    for (std::size_t s = 0; s < request.splines.size(); ++s) {
        const df_u32 candidates = request.splines[s].candidates;
        for (std::size_t first = 0; first < candidates; first += fire_group_) {
            group_spline_host_.push_back(static_cast<df_u32>(s));
            group_first_host_.push_back(static_cast<df_u32>(first));
        }
    }
    const std::size_t groups = group_spline_host_.size();
    if (groups == 0) {
        out.resize(0);
        return;
    }
    const std::size_t slots = groups * fire_group_;
    if (slots > 0xffffffffu) throw BackendError("OpenCL generate_fire: more than 2^32 candidates");
    // The kernels index tables with 32-bit signed offsets.
    if (request.tables.size() > 0x7fffffffu) throw BackendError("OpenCL generate_fire: more than 2^31 table floats");

    // The inputs in place (shared memory; read only, no kernel writes them) or copied in.
    HostViews inputs(context_.get(), queue_.get());
    const std::pair<const void*, std::size_t> in[5] = {{request.splines.data(), request.splines.size_bytes()},
                                                       {group_spline_host_.data(), groups * sizeof(df_u32)},
                                                       {group_first_host_.data(), groups * sizeof(df_u32)},
                                                       {request.tables.data(), request.tables.size_bytes()},
                                                       {request.profiles.data(), request.profiles.size_bytes()}};
    DeviceArray* copies[5] = {&fire_splines_, &fire_group_spline_, &fire_group_first_, &fire_tables_, &fire_profiles_};
    for (int i = 0; i < 5; ++i) {
        if (host_views_ && in[i].second > 0) {
            fire_in_[i] = inputs.add(const_cast<void*>(in[i].first), in[i].second, CL_MEM_READ_ONLY);
        } else {
            upload(*copies[i], in[i].first, in[i].second);
            fire_in_[i] = copies[i]->mem.get();
        }
    }
    reserve(fire_accepted_, slots * sizeof(cl_uchar));
    reserve(fire_group_count_, groups * sizeof(cl_uint));
    reserve(fire_offset_, (groups + 1) * sizeof(cl_uint));
    // The forms (flags) present: each launch handles one.
    fire_forms_.clear();
    for (const df_fire_spline& sp : request.splines)
        if (std::find(fire_forms_.begin(), fire_forms_.end(), sp.flags) == fire_forms_.end())
            fire_forms_.push_back(sp.flags);

    if (fire_loops_)
        place_fire_by_loops(groups);
    else
        place_fire_by_items(groups, slots);
    exclusive_scan(fire_group_count_, fire_offset_, groups);

    cl_uint accepted = 0;
    transfer_bytes_ += sizeof accepted;
    cl_check(clEnqueueReadBuffer(queue_.get(), fire_offset_.mem.get(), CL_TRUE, groups * sizeof(cl_uint),
                                 sizeof accepted, &accepted, 0, nullptr, nullptr),
             "clEnqueueReadBuffer (fire particle count)");
    out.resize(accepted);
    if (accepted == 0) return;

    // The nine output columns: the host's own arrays, wrapped (shared memory),
    // or device buffers read back afterwards.
    void* const hosts[9] = {out.x.data(),  out.y.data(),  out.z.data(),  out.temperature.data(), out.age.data(),
                            out.vx.data(), out.vy.data(), out.vz.data(), out.id.data()};
    const std::size_t float_bytes = accepted * sizeof(float);
    const std::size_t id_bytes = accepted * sizeof(cl_ulong);
    HostViews views(context_.get(), queue_.get());
    cl_mem columns[9];
    for (int i = 0; i < 9; ++i) {
        const std::size_t bytes = i < 8 ? float_bytes : id_bytes;
        DeviceArray& array = i < 8 ? fire_out_[i] : fire_out_id_;
        columns[i] = host_views_ ? views.add(hosts[i], bytes, CL_MEM_WRITE_ONLY)
                                 : reserve(array, bytes);
    }
    if (fire_loops_)
        write_fire_by_loops(groups, static_cast<cl_uint>(request.tables.size()), columns);
    else
        write_fire_by_items(accepted, slots, columns);

    if (host_views_) {
        views.synchronize();
    } else {
        download_all(fire_out_, hosts, 8, float_bytes);
        download_all(&fire_out_id_, hosts + 8, 1, id_bytes);
    }
}

// Work-item per candidate (GPUs): places, then per group ranks and counts.
void OpenCLBackendImpl::place_fire_by_items(std::size_t groups, std::size_t slots)
{
    reserve(fire_rank_, slots * sizeof(cl_ushort));
    const ClKernel& c = fire_places_;
    fire_input_args(c, 0);
    arg(c, 5, fire_accepted_);
    for (const df_u32 form : fire_forms_) {
        arg(c, 6, static_cast<cl_uint>(form));
        launch(c, slots, fire_group_, "clEnqueueNDRangeKernel df_fire_places");
    }

    const ClKernel& r = fire_ranks_;
    arg(r, 0, fire_accepted_);
    arg(r, 1, fire_rank_);
    arg(r, 2, fire_group_count_);
    arg(r, 3, static_cast<cl_uint>(groups));
    launch(r, groups, ranks_group_, "clEnqueueNDRangeKernel df_fire_group_ranks");
}

// Work-item per output particle (GPUs): each accepted slot's place, then the particles.
void OpenCLBackendImpl::write_fire_by_items(cl_uint accepted, std::size_t slots, const cl_mem* columns)
{
    reserve(fire_index_, accepted * sizeof(cl_uint));
    const ClKernel& m = fire_scatter_;
    arg(m, 0, fire_rank_);
    arg(m, 1, fire_offset_);
    arg(m, 2, fire_index_);
    launch(m, slots, fire_group_, "clEnqueueNDRangeKernel df_fire_scatter");

    const ClKernel& p = fire_particles_;
    arg(p, 0, fire_index_);
    arg(p, 1, accepted);
    fire_input_args(p, 2);
    for (cl_uint i = 0; i < 9; ++i) arg(p, 8 + i, columns[i]);
    for (const df_u32 form : fire_forms_) {
        arg(p, 7, static_cast<cl_uint>(form));
        launch(p, accepted, fire_group_, "clEnqueueNDRangeKernel df_fire_particles");
    }
}

// Work-item per candidate group, a loop inside (CPU devices): flags and counts.
void OpenCLBackendImpl::place_fire_by_loops(std::size_t groups)
{
    for (const df_u32 form : fire_forms_) {
        const FireLoopProgram& program = fire_loop_program(form);
        const ClKernel& k = program.place;
        fire_input_args(k, 0);
        arg(k, 5, fire_accepted_);
        arg(k, 6, fire_group_count_);
        arg(k, 7, static_cast<cl_uint>(groups));
        launch(k, groups, kFireLoopGroup, "clEnqueueNDRangeKernel df_fire_place_groups");
    }
}

// ... then each group's accepted candidates mapped into output[offset + rank].
void OpenCLBackendImpl::write_fire_by_loops(std::size_t groups, cl_uint table_floats, const cl_mem* columns)
{
    for (const df_u32 form : fire_forms_) {
        const FireLoopProgram& program = fire_loop_program(form);
        const ClKernel& k = program.write;
        fire_input_args(k, 0);
        arg(k, 5, fire_accepted_);
        arg(k, 6, fire_offset_);
        arg(k, 7, static_cast<cl_uint>(groups));
        for (cl_uint i = 0; i < 9; ++i) arg(k, 8 + i, columns[i]);
        arg(k, 17, table_floats);  // the staged loops' row loads stop short of the end
        arg(k, 18, fire_set_bits_);
        launch(k, groups, kFireLoopGroup, "clEnqueueNDRangeKernel df_fire_write_groups");
    }
}

const OpenCLBackendImpl::FireLoopProgram& OpenCLBackendImpl::fire_loop_program(df_u32 form)
{
    auto it = fire_loop_programs_.find(form);
    if (it != fire_loop_programs_.end()) return it->second;
    FireLoopProgram p;
    p.program = build_embedded("fire_loops.cl", "-DDF_FIRE_GROUP=" + std::to_string(fire_group_) +
                                                    " -DDF_FIRE_FORM=" + std::to_string(form) + "u" +
                                                    " -DDF_FIRE_LANES=" + std::to_string(fire_lanes_));
    p.place = kernel(p.program, "df_fire_place_groups");
    p.write = kernel(p.program, "df_fire_write_groups");
    return fire_loop_programs_.emplace(form, std::move(p)).first->second;
}

// Volumes -------------------------------------------------------------------

void OpenCLBackendImpl::rasterize(const FireParticles& fire, const SmokeParticles& smoke,
                                  const df_volume_params& params, VolumeGrid& grid)
{
    grid.reshape(params);
    const std::size_t voxels = grid.voxels();
    if (voxels == 0) return;
    if (voxels * DF_VOLUME_SUMS > 0xffffffffu) throw BackendError("OpenCL rasterize: grid too large for 32-bit indexing");
    const std::size_t n = std::min({fire.x.size(), fire.y.size(), fire.z.size(), fire.temperature.size(),
                                    fire.vx.size(), fire.vy.size(), fire.vz.size()});
    const std::size_t m = std::min({smoke.x.size(), smoke.y.size(), smoke.z.size(), smoke.density.size()});
    if (n > 0xffffffffu || m > 0xffffffffu) throw BackendError("OpenCL rasterize: too many particles for 32-bit indexing");

    const std::size_t sum_bytes = voxels * DF_VOLUME_SUMS * sizeof(df_i64);
    zero(volume_sums_, sum_bytes);
    if (n > 0) {
        const std::vector<float>* columns[7] = {&fire.x, &fire.y, &fire.z, &fire.temperature,
                                                &fire.vx, &fire.vy, &fire.vz};
        const ClKernel& k = volume_fire_;
        for (cl_uint i = 0; i < 7; ++i) {
            upload(volume_fire_in_[i], columns[i]->data(), n * sizeof(float));
            arg(k, i, volume_fire_in_[i]);
        }
        arg(k, 7, static_cast<cl_uint>(n));
        arg(k, 8, params);
        arg(k, 9, volume_sums_);
        launch(k, n, volume_group_, "clEnqueueNDRangeKernel df_volume_fire");
    }
    if (m > 0) {
        const std::vector<float>* columns[4] = {&smoke.x, &smoke.y, &smoke.z, &smoke.density};
        const ClKernel& k = volume_soot_;
        for (cl_uint i = 0; i < 4; ++i) {
            upload(volume_smoke_in_[i], columns[i]->data(), m * sizeof(float));
            arg(k, i, volume_smoke_in_[i]);
        }
        arg(k, 4, static_cast<cl_uint>(m));
        arg(k, 5, params);
        arg(k, 6, volume_sums_);
        launch(k, m, volume_group_, "clEnqueueNDRangeKernel df_volume_soot");
    }
    // The floats are made on the host by the same df_volume_finish as the
    // reference (it divides in double, which OpenCL devices need not have).
    volume_sums_host_.resize(voxels * DF_VOLUME_SUMS);
    download(volume_sums_, volume_sums_host_.data(), sum_bytes);
    finish_volume(volume_sums_host_.data(), params, grid, 0, voxels);
}

// Host work -------------------------------------------------------------------

// The host's share of a frame (the lattice, frame stats, shading the volume
// medium, smoke advection) runs on the host's cores while the device waits
// for it: blocks of kHostBlockItems handed to whichever thread is free, as
// the OpenMP backend hands them out, on threads started once. Items are
// independent, so the bits are the serial reference's.
void OpenCLBackendImpl::for_each_block(std::size_t n, const std::function<void(std::size_t, std::size_t)>& body)
{
    constexpr std::size_t kItems = kHostBlockItems;
    const std::size_t blocks = (n + kItems - 1) / kItems;
    if (blocks <= 1) {
        if (n > 0) body(0, n);
        return;
    }
    std::atomic<std::size_t> next{0};
    host_threads_.run(std::min(blocks, host_threads_.threads()), [&](std::size_t) {
        for (std::size_t b = next.fetch_add(1); b < blocks; b = next.fetch_add(1))
            body(b * kItems, std::min(n, (b + 1) * kItems));
    });
}

// Ray march -----------------------------------------------------------------

void OpenCLBackendImpl::march(const VolumeMedium& medium, const df_render_params& params, Image& image)
{
    begin_march_image(params, medium.params, image);
    const std::size_t pixels = image.pixels();
    if (pixels == 0) return;
    if (pixels * 8 > 0xffffffffu) throw BackendError("OpenCL march: image too large for 32-bit indexing");
    if (!march_program_) {
        march_program_ = build_embedded("march.cl", "");
        march_pixels_ = kernel(march_program_, "df_march_pixels");
        std::size_t limit = 1;
        clGetKernelWorkGroupInfo(march_pixels_.get(), device_.device, CL_KERNEL_WORK_GROUP_SIZE, sizeof limit, &limit,
                                 nullptr);
        // Rays differ widely in cost: on a CPU device small groups spread
        // them evenly over the cores (16 ran 1.1x faster than 256 on PoCL);
        // a GPU wants whole wavefronts.
        march_group_ = std::min<std::size_t>(group_size_for(limit), device_.type & CL_DEVICE_TYPE_CPU ? 16 : 64);
    }
    const bool passes = medium.params.passes != 0;
    const ClKernel& k = march_pixels_;
    upload(march_fire_, medium.fire.data(), medium.fire.size() * sizeof(float));
    upload(march_soot_, medium.soot.data(), medium.soot.size() * sizeof(float));
    upload(march_bricks_, medium.bricks.data(), medium.bricks.size());
    reserve(march_rgba_, pixels * 4 * sizeof(float));
    reserve(march_passes_, passes ? pixels * 8 * sizeof(float) : 0);
    const cl_uint count = static_cast<cl_uint>(pixels);
    args(k, march_fire_, march_soot_, march_bricks_, medium.params, params, count, march_rgba_, march_passes_);
    launch(k, pixels, march_group_, "clEnqueueNDRangeKernel df_march_pixels");
    download(march_rgba_, image.rgba.data(), pixels * 4 * sizeof(float));
    if (!passes) return;
    march_passes_host_.resize(pixels * 8);
    download(march_passes_, march_passes_host_.data(), pixels * 8 * sizeof(float));
    const float* plane = march_passes_host_.data();
    std::copy(plane, plane + pixels, image.depth.begin());
    std::copy(plane + pixels, plane + 2 * pixels, image.temperature.begin());
    std::copy(plane + 2 * pixels, plane + 5 * pixels, image.emission.begin());
    std::copy(plane + 5 * pixels, plane + 6 * pixels, image.smoke.begin());
    std::copy(plane + 6 * pixels, plane + 8 * pixels, image.motion.begin());
}

// Splat ---------------------------------------------------------------------

void OpenCLBackendImpl::splat(const FireParticles& particles, const df_render_params& params, Image& image)
{
    const int width = std::max(params.camera.width, 0);
    const int height = std::max(params.camera.height, 0);
    image.resize(width, height);
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    if (pixels == 0) return;
    if (pixels * 4 > 0xffffffffu) throw BackendError("OpenCL splat: image too large for 32-bit indexing");
    const std::size_t n = std::min({particles.x.size(), particles.y.size(), particles.z.size(),
                                    particles.temperature.size(), particles.age.size()});

    const Image::Request request = image.request;
    const bool moving = velocity_column(particles.vx, n) && velocity_column(particles.vy, n) &&
                        velocity_column(particles.vz, n);
    // Particles without velocities are drawn still, as the serial reference
    // draws them (at zero velocity); the kernels then read no velocity.
    df_render_params still_params = params;
    if (!moving) still_params.shutter_open = still_params.shutter_close = 0.0f;
    const df_render_params& P = still_params;
    const bool streaked = P.shutter_close > P.shutter_open;
    if (request.passes && !moving) splat_no_velocity_.assign(n, 0.0f);
    const std::vector<float>* still = &splat_no_velocity_;
    const std::vector<float>* columns[8] = {&particles.x,  &particles.y,  &particles.z,
                                            &particles.temperature, &particles.age,
                                            moving ? &particles.vx : still, moving ? &particles.vy : still,
                                            moving ? &particles.vz : still};
    const int column_count = request.passes || streaked ? 8 : 5;
    // The particle columns in place (shared memory) or copied in; released
    // after the image's blocking read, when no kernel uses them any more.
    HostViews views(context_.get(), queue_.get());
    cl_mem inputs[8];
    for (int i = 0; i < column_count; ++i) {
        const std::size_t bytes = n * sizeof(float);
        if (host_views_ && n > 0) {
            // Read only: no kernel writes the particles.
            inputs[i] = views.add(const_cast<float*>(columns[i]->data()), bytes, CL_MEM_READ_ONLY);
        } else {
            upload(splat_particle_[i], columns[i]->data(), bytes);
            inputs[i] = splat_particle_[i].mem.get();
        }
    }
    // Unread velocity arguments: any buffer of n floats.
    for (int i = column_count; i < 8; ++i) inputs[i] = inputs[0];
    zero(splat_sums_, pixels * 4 * sizeof(cl_uint));
    if (request.passes) zero(splat_pass_sums_, pixels * DF_PASS_CHANNELS * sizeof(cl_ulong));
    if (n > 0) {
        if (splat_tiles_)
            splat_with_tiles(inputs, n, P, request);
        else
            splat_with_atomics(inputs, n, P, request);
    }
    reserve(splat_rgba_, pixels * 4 * sizeof(float));
    const ClKernel& f = splat_finish_;
    arg(f, 0, splat_sums_);
    arg(f, 1, static_cast<cl_uint>(pixels));
    arg(f, 2, params);
    arg(f, 3, splat_rgba_);
    launch(f, pixels, splat_group_, "clEnqueueNDRangeKernel df_splat_finish_pixels");
    download(splat_rgba_, image.rgba.data(), pixels * 4 * sizeof(float));
    if (request.passes) finish_splat_passes(pixels, image);
}

// The pass means are host code shared by every backend (splat_finish_passes),
// so the sums come back with the alpha counts they are divided by.
void OpenCLBackendImpl::finish_splat_passes(std::size_t pixels, Image& image)
{
    splat_counts_host_.resize(pixels * 4);
    splat_pass_sums_host_.resize(pixels * DF_PASS_CHANNELS);
    download(splat_sums_, splat_counts_host_.data(), pixels * 4 * sizeof(cl_uint));
    download(splat_pass_sums_, splat_pass_sums_host_.data(), pixels * DF_PASS_CHANNELS * sizeof(cl_ulong));
    allocate_splat_passes(image);
    splat_finish_passes(splat_counts_host_.data(), splat_pass_sums_host_.data(), 0, pixels, image);
}

void OpenCLBackendImpl::splat_with_atomics(const cl_mem* particles, std::size_t n, const df_render_params& params,
                                           const Image::Request& request)
{
    if (request.passes) {
        const ClKernel& k = splat_particles_passes_;
        splat_particle_args(k, particles);
        args_from(k, 8, static_cast<cl_uint>(n), params, request.frame_time, splat_sums_, splat_pass_sums_);
        launch(k, n, splat_group_, "clEnqueueNDRangeKernel df_splat_particles_passes");
        return;
    }
    const ClKernel& k = splat_particles_;
    splat_particle_args(k, particles);
    args_from(k, 8, static_cast<cl_uint>(n), params, splat_sums_);
    launch(k, n, splat_group_, "clEnqueueNDRangeKernel df_splat_particles");
}

void OpenCLBackendImpl::splat_with_tiles(const cl_mem* particles, std::size_t n, const df_render_params& params,
                                         const Image::Request& request)
{
    const std::size_t tiles_x = round_up(static_cast<std::size_t>(params.camera.width), kSplatTile) / kSplatTile;
    const std::size_t tiles_y = round_up(static_cast<std::size_t>(params.camera.height), kSplatTile) / kSplatTile;
    const std::size_t tiles = tiles_x * tiles_y;
    const std::size_t blocks = round_up(n, kSplatBlock) / kSplatBlock;
    const std::size_t bins = tiles * blocks;
    if (bins + 1 > 0xffffffffu || tiles_x > 0xffff || tiles_y > 0xffff)
        throw BackendError("OpenCL splat: too many particles times tiles for 32-bit indexing");

    reserve(splat_range_, n * sizeof(cl_uint2));
    const ClKernel& r = splat_tile_ranges_;
    splat_particle_args(r, particles);
    args_from(r, 8, static_cast<cl_uint>(n), params, splat_range_);
    launch(r, n, splat_group_, "clEnqueueNDRangeKernel df_splat_tile_ranges");

    zero(splat_tile_count_buffer_, bins * sizeof(cl_uint));
    const ClKernel& c = splat_tile_count_;
    arg(c, 0, splat_range_);
    arg(c, 1, static_cast<cl_uint>(n));
    arg(c, 2, static_cast<cl_uint>(blocks));
    arg(c, 3, static_cast<cl_uint>(tiles_x));
    arg(c, 4, splat_tile_count_buffer_);
    launch(c, blocks, tile_group_, "clEnqueueNDRangeKernel df_splat_tile_count");

    reserve(splat_tile_offset_, (bins + 1) * sizeof(cl_uint));
    exclusive_scan(splat_tile_count_buffer_, splat_tile_offset_, bins);
    cl_uint entries = 0;
    transfer_bytes_ += sizeof entries;
    cl_check(clEnqueueReadBuffer(queue_.get(), splat_tile_offset_.mem.get(), CL_TRUE, bins * sizeof(cl_uint),
                                 sizeof entries, &entries, 0, nullptr, nullptr),
             "clEnqueueReadBuffer (splat tile list size)");
    if (entries == 0) return;

    reserve(splat_tile_cursor_, (bins + 1) * sizeof(cl_uint));
    cl_check(clEnqueueCopyBuffer(queue_.get(), splat_tile_offset_.mem.get(), splat_tile_cursor_.mem.get(), 0, 0,
                                 (bins + 1) * sizeof(cl_uint), 0, nullptr, nullptr),
             "clEnqueueCopyBuffer (splat tile cursors)");
    reserve(splat_tile_list_, entries * sizeof(cl_uint));
    const ClKernel& f = splat_tile_fill_;
    arg(f, 0, splat_range_);
    arg(f, 1, static_cast<cl_uint>(n));
    arg(f, 2, static_cast<cl_uint>(blocks));
    arg(f, 3, static_cast<cl_uint>(tiles_x));
    arg(f, 4, splat_tile_cursor_);
    arg(f, 5, splat_tile_list_);
    launch(f, blocks, tile_group_, "clEnqueueNDRangeKernel df_splat_tile_fill");

    if (request.passes) {
        const ClKernel& t = splat_tiles_passes_;
        splat_particle_args(t, particles);
        args_from(t, 8, params, request.frame_time, splat_tile_offset_, static_cast<cl_uint>(blocks),
                  static_cast<cl_uint>(tiles_x), static_cast<cl_uint>(tiles), splat_tile_list_, splat_sums_,
                  splat_pass_sums_);
        launch(t, tiles, tile_group_, "clEnqueueNDRangeKernel df_splat_tiles_passes");
        return;
    }
    const ClKernel& t = splat_tiles_kernel_;
    splat_particle_args(t, particles);
    args_from(t, 8, params, splat_tile_offset_, static_cast<cl_uint>(blocks), static_cast<cl_uint>(tiles_x),
              static_cast<cl_uint>(tiles), splat_tile_list_, splat_sums_);
    launch(t, tiles, tile_group_, "clEnqueueNDRangeKernel df_splat_tiles");
}

void OpenCLBackendImpl::exclusive_scan(DeviceArray& count, DeviceArray& offset, std::size_t n)
{
    arg(scan_, 0, count);
    arg(scan_, 1, offset);
    arg(scan_, 2, static_cast<cl_uint>(n));
    launch(scan_, fire_group_, fire_group_, "clEnqueueNDRangeKernel df_exclusive_scan");
}

void OpenCLBackendImpl::zero(DeviceArray& array, std::size_t bytes)
{
    reserve(array, bytes);
    const cl_uint zero = 0;
    cl_check(clEnqueueFillBuffer(queue_.get(), array.mem.get(), &zero, sizeof zero, 0, round_up(bytes, sizeof zero), 0,
                                 nullptr, nullptr),
             "clEnqueueFillBuffer");
}

}  // namespace

// Entry points ------------------------------------------------------------------

std::unique_ptr<Backend> make_opencl_backend(const BackendOptions& options)
{
    return std::make_unique<OpenCLBackendImpl>(options);
}

bool opencl_has_gpu()
{
    try {
        for (const ClDeviceInfo& d : cl_list_devices())
            if (d.type & CL_DEVICE_TYPE_GPU) return true;
    } catch (...) {
        // a broken runtime counts as no GPU
    }
    return false;
}

std::vector<std::string> opencl_describe_devices()
{
    std::vector<std::string> lines;
    const std::vector<ClDeviceInfo> devices = cl_list_devices();
    if (devices.empty()) {
        lines.push_back("  opencl: no OpenCL platform or device found (is an ICD such as pocl-opencl-icd installed?)");
        return lines;
    }
    cl_platform_id platform = nullptr;
    for (std::size_t i = 0; i < devices.size(); ++i) {
        if (devices[i].platform != platform) {
            platform = devices[i].platform;
            lines.push_back("  opencl platform: " + devices[i].platform_name);
        }
        lines.push_back("    " + cl_device_line(i, devices[i]));
    }
    return lines;
}

}  // namespace dragonfire::core
