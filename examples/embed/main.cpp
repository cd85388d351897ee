// Runs a scene for 5 frames on two backends and checks that their fire
// particles are identical, bit for bit: the library's core promise.
#include <dragonfire/dragonfire.h>

#include <cstdio>
#include <cstring>
#include <exception>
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
        const std::vector<float> openmp = particles_after(scene, "openmp", 5);
        const bool same = serial.size() == openmp.size() &&
                          std::memcmp(serial.data(), openmp.data(), serial.size() * sizeof(float)) == 0;
        std::printf("dragonfire %s: %zu particles, serial %s openmp\n", dragonfire::version(), serial.size() / 5,
                    same ? "==" : "!=");
        return same ? 0 : 1;
    } catch (const dragonfire::SceneError& error) {
        for (const dragonfire::Problem& problem : error.problems()) std::fprintf(stderr, "%s\n", problem.line().c_str());
        return 2;
    } catch (const std::exception& error) {
        std::fprintf(stderr, "embed: %s\n", error.what());
        return 1;
    }
}
