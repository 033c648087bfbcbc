// A stand-in for p-ranav/argparse (MIT), with only what MPS-Basic's main.cpp
// calls: add_argument(short, long).required().help().action(f), parse_args,
// get<std::string>, operator<<. The peer benchmark builds MPS-Basic offline,
// where the real header cannot be fetched; this file changes nothing in the
// simulation. Pass --argparse DIR to benches/peers/peers.py to use the real one.
#pragma once
#include <functional>
#include <map>
#include <ostream>
#include <stdexcept>
#include <string>
#include <deque>

namespace argparse {

class Argument {
public:
    Argument(std::string s, std::string l) : shortName(std::move(s)), longName(std::move(l)) {}
    Argument& required() { isRequired = true; return *this; }
    Argument& help(const std::string& h) { helpText = h; return *this; }
    template <class F> Argument& action(F f) {
        act = [f](const std::string& v) { return std::string(f(v)); };
        return *this;
    }
    std::string shortName, longName, helpText, value;
    bool isRequired = false, isSet = false;
    std::function<std::string(const std::string&)> act;
};

class ArgumentParser {
public:
    explicit ArgumentParser(std::string name) : programName(std::move(name)) {}
    Argument& add_argument(const std::string& s, const std::string& l) {
        args.emplace_back(s, l);
        return args.back();
    }
    void parse_args(int argc, char** argv) {
        for (int i = 1; i < argc; ++i) {
            std::string a = argv[i];
            Argument* hit = nullptr;
            for (auto& x : args)
                if (a == x.shortName || a == x.longName) hit = &x;
            if (!hit) throw std::runtime_error("unknown argument " + a);
            if (i + 1 >= argc) throw std::runtime_error(a + ": missing value");
            std::string v = argv[++i];
            hit->value = hit->act ? hit->act(v) : v;
            hit->isSet = true;
        }
        for (auto& x : args)
            if (x.isRequired && !x.isSet) throw std::runtime_error(x.longName + ": required");
    }
    template <class T> T get(const std::string& name) const {
        for (auto& x : args)
            if (x.longName == name || x.shortName == name) return x.value;
        throw std::runtime_error("no argument " + name);
    }
    friend std::ostream& operator<<(std::ostream& os, const ArgumentParser& p) {
        os << "Usage: " << p.programName;
        for (auto& x : p.args) os << " " << x.longName << " VALUE";
        return os << "\n";
    }

private:
    std::string programName;
    std::deque<Argument> args;  // stable references while adding
};

}  // namespace argparse
