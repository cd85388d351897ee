// Every failure of the library is an exception derived from dragonfire::Error.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace dragonfire {

class Error : public std::runtime_error {
public:
    enum class Kind {
        scene,    // the scene is invalid (SceneError carries every problem)
        backend,  // a backend is unknown, not compiled in, or failed to start or run
        io,       // a file could not be read or written
    };
    Error(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
    Kind kind() const noexcept { return kind_; }

private:
    Kind kind_;
};

// One problem of a scene: `path: message`, where path is the JSON path of the
// offending value ("emitters[0].radius"; empty for the whole scene) and the
// message ends with what was expected.
struct Problem {
    std::string path;
    std::string message;
    std::string line() const { return path.empty() ? message : path + ": " + message; }
};

class SceneError : public Error {
public:
    explicit SceneError(std::vector<Problem> problems)
        : Error(Kind::scene, summary(problems)), problems_(std::move(problems))
    {
    }
    const std::vector<Problem>& problems() const noexcept { return problems_; }

private:
    static std::string summary(const std::vector<Problem>& problems)
    {
        std::string text = "scene rejected (" + std::to_string(problems.size()) +
                           (problems.size() == 1 ? " problem)" : " problems)");
        if (!problems.empty()) text += ": " + problems.front().line();
        return text;
    }
    std::vector<Problem> problems_;
};

}  // namespace dragonfire
