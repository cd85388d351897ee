// Runs a scene for 5 frames on two backends and checks that their fire
// particles are identical, bit for bit: the library's core promise. Without
// the OpenMP backend (a portable build) the second run is serial again, on
// another thread, which checks that a simulation depends on nothing global.
#include <dragonfire/dragonfire.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <thread>
#include <vector>

namespace {

std::vector<float> particles_after(const dragonfire::Scene& scene, const char* backend, int frames)
{
    dragonfire::SimulationOptions options;
    options.backend = backend;
    dragonfire::Simulation simulation(scene, options);
    for (int i = 0; i < frames; ++i) simulation.step();
    const dragonfire::FireView fire = simulation.fire();
    std::vector<float> flat;
    for (const dragonfire::View<float>& v : {fire.x, fire.y, fire.z, fire.temperature, fire.age}) {
        flat.insert(flat.end(), v.begin(), v.end());
    }
    return flat;
}

bool has_backend(const std::string& name)
{
    const std::vector<std::string> names = dragonfire::backends();
    return std::find(names.begin(), names.end(), name) != names.end();
}

std::vector<float> particles_on_another_thread(const dragonfire::Scene& scene, const char* backend, int frames)
{
    std::vector<float> flat;
    std::exception_ptr failure;
    std::thread worker([&] {
        try {
            flat = particles_after(scene, backend, frames);
        } catch (...) {
            failure = std::current_exception();
        }
    });
    worker.join();
    if (failure) std::rethrow_exception(failure);
    return flat;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: embed SCENE.json\n");
        return 2;
    }
    try {
        const dragonfire::Scene scene = dragonfire::Scene::from_file(argv[1]);
        const std::vector<float> serial = particles_after(scene, "serial", 5);
        const bool openmp = has_backend("openmp");
        const std::vector<float> other =
            openmp ? particles_after(scene, "openmp", 5) : particles_on_another_thread(scene, "serial", 5);
        const bool same = serial.size() == other.size() &&
                          std::memcmp(serial.data(), other.data(), serial.size() * sizeof(float)) == 0;
        std::printf("dragonfire %s: %zu particles, serial %s %s\n", dragonfire::version(), serial.size() / 5,
                    same ? "==" : "!=", openmp ? "openmp" : "serial on another thread");
        return same ? 0 : 1;
    } catch (const dragonfire::SceneError& error) {
        for (const dragonfire::Problem& problem : error.problems()) std::fprintf(stderr, "%s\n", problem.line().c_str());
        return 2;
    } catch (const std::exception& error) {
        std::fprintf(stderr, "embed: %s\n", error.what());
        return 1;
    }
}
