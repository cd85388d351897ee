#include "backends/serial/serial_backend.h"

#include "backends/march_rows.h"

#include "kernels/df_fire.h"
#include "kernels/df_integrate.h"

namespace dragonfire::core {
namespace {

class SerialBackend final : public Backend {
public:
    std::string name() const override { return "serial"; }
    std::string description() const override { return "serial reference, one thread"; }

    void integrate(const PointArrays& p, const df_integrate_params& params,
                   std::span<const df_wind> winds) override
    {
        for (std::size_t i = 0; i < p.count; ++i) {
            df_integrate_point(&p.x[i], &p.y[i], &p.z[i], &p.temperature[i], &p.age[i], p.vx[i], p.vy[i],
                               p.vz[i], p.spline_id[i], p.point_id[i], &params, winds.data());
        }
    }

    void generate_fire(const FireRequest& request, FireParticles& out) override
    {
        std::size_t total = 0;
        for (const df_fire_spline& s : request.splines) total += s.candidates;
        out.resize(total);  // upper bound; trimmed below (capacity is kept)
        std::size_t n = 0;
        for (const df_fire_spline& s : request.splines) {
            // Velocities (three table lookups) only for the accepted candidates.
            df_fire_spline place = s;
            place.flags &= ~DF_FIRE_VELOCITY;
            for (df_u32 c = 0; c < s.candidates; ++c) {
                df_u32 low = 0;
                const df_i32 ok = df_fire_particle(request.tables.data(), request.profiles.data(), &place, c,
                                                   &out.x[n], &out.y[n], &out.z[n], &out.temperature[n],
                                                   &out.age[n], &out.vx[n], &out.vy[n], &out.vz[n], &low);
                if (!ok) continue;
                if (s.flags & DF_FIRE_VELOCITY)
                    df_fire_particle_velocity(request.tables.data(), &s, c, &out.vx[n], &out.vy[n], &out.vz[n]);
                out.id[n] = fire_particle_id(s.spline_id, low);
                ++n;
            }
        }
        out.resize(n);
    }

    void splat(const FireParticles& particles, const df_render_params& params, Image& image) override
    {
        splat_serial(particles, params, image);
    }

    void rasterize(const FireParticles& fire, const SmokeParticles& smoke, const df_volume_params& params,
                   VolumeGrid& grid) override
    {
        rasterize_serial(fire, smoke, params, grid);
    }

    void march(const VolumeMedium& medium, const df_render_params& params, Image& image) override
    {
        begin_march_image(params, medium.params, image);
        march_rows(medium, params, image, 0, image.height);
    }
};

}  // namespace

std::unique_ptr<Backend> make_serial_backend() { return std::make_unique<SerialBackend>(); }

}  // namespace dragonfire::core
