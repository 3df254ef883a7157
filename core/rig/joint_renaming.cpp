#include "core/rig/joint_renaming.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "core/error.h"

namespace rt {

namespace {

enum class Side { None, Left, Right };

struct ParsedName {
    Side side = Side::None;
    std::vector<std::string> words;  // lower case
};

bool startsWith(const std::string& s, const std::string& p) {
    return s.size() >= p.size() && s.compare(0, p.size(), p) == 0;
}
bool endsWith(const std::string& s, const std::string& p) {
    return s.size() >= p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
}
bool isUpper(char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; }
bool isDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }
std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

/// Words of a name: split at '_', '.', ' ', ':' and before an upper-case letter that follows a lower-case one.
std::vector<std::string> splitWords(const std::string& s) {
    std::vector<std::string> out;
    std::string word;
    for (size_t i = 0; i < s.size(); ++i) {
        const char c = s[i];
        if (c == '_' || c == '.' || c == ' ' || c == ':' || c == '-') {
            if (!word.empty()) out.push_back(lower(word));
            word.clear();
            continue;
        }
        if (isUpper(c) && i > 0 && !word.empty() && !isUpper(s[i - 1])) {
            out.push_back(lower(word));
            word.clear();
        }
        word += c;
    }
    if (!word.empty()) out.push_back(lower(word));
    return out;
}

ParsedName parseName(std::string n) {
    ParsedName out;
    if (startsWith(n, "mixamorig:")) n = n.substr(10);
    if (startsWith(n, "Bip01 ")) {
        n = n.substr(6);
        if (startsWith(n, "L ") || startsWith(n, "R ")) {
            out.side = n[0] == 'L' ? Side::Left : Side::Right;
            n = n.substr(2);
        }
        out.words = splitWords(n);
        return out;
    }
    // Rigify's trailing number after the side: upper_arm.L.01, thigh.L.001.
    std::string core = n;
    size_t end = core.size();
    while (end > 0 && isDigit(core[end - 1])) --end;
    if (end < core.size() && end >= 3 && core[end - 1] == '.' && (core[end - 3] == '.' || core[end - 3] == '_'))
        core = core.substr(0, end - 1);
    // A side as a suffix of `s` or a prefix of it (left, right): the side and the words of the rest.
    const auto sideAffix = [&out](const char* const (&affixes)[4][2], const std::string& s, bool prefix) {
        for (const auto& pair : affixes)
            for (int side = 0; side < 2; ++side) {
                const std::string affix = pair[side];
                if (s.size() > affix.size() && (prefix ? startsWith(s, affix) : endsWith(s, affix))) {
                    out.side = side == 0 ? Side::Left : Side::Right;
                    out.words = splitWords(prefix ? s.substr(affix.size()) : s.substr(0, s.size() - affix.size()));
                    return true;
                }
            }
        return false;
    };
    static const char* const kSuffixes[4][2] = {{"_L", "_R"}, {".L", ".R"}, {"_l", "_r"}, {".l", ".r"}};
    if (sideAffix(kSuffixes, core, false)) return out;
    static const char* const kPrefixes[4][2] = {{"l_", "r_"}, {"L_", "R_"}, {"left_", "right_"}, {"Left_", "Right_"}};
    if (sideAffix(kPrefixes, n, true)) return out;
    for (const char* w : {"Left", "Right"})  // LeftArm, LeftUpLeg (not "Leftover": a capital must follow)
        if (n.size() > std::string(w).size() && startsWith(n, w) && isUpper(n[std::string(w).size()])) {
            out.side = w[0] == 'L' ? Side::Left : Side::Right;
            out.words = splitWords(n.substr(std::string(w).size()));
            return out;
        }
    out.words = splitWords(n);
    return out;
}

std::string joined(const std::vector<std::string>& words, const std::string& sep) {
    std::string s;
    for (size_t i = 0; i < words.size(); ++i) s += (i ? sep : "") + words[i];
    return s;
}

std::string capitalized(std::string w) {
    if (!w.empty()) w[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(w[0])));
    return w;
}

std::string camel(const std::vector<std::string>& words) {
    std::string s;
    for (const std::string& w : words) s += capitalized(w);
    return s;
}

}  // namespace

namespace {

/// Every style and its name, in the order of allNamingStyles.
const std::vector<std::pair<NamingStyle, const char*>>& styleNames() {
    static const std::vector<std::pair<NamingStyle, const char*>> names = {
        {NamingStyle::SuffixUnderscore, "suffix_underscore"}, {NamingStyle::PrefixLower, "prefix_lower"},
        {NamingStyle::SuffixDot, "suffix_dot"},               {NamingStyle::Rigify, "rigify"},
        {NamingStyle::LeftRightWord, "left_right_word"},      {NamingStyle::Mixamo, "mixamo"},
        {NamingStyle::Biped, "biped"}};
    return names;
}

}  // namespace

std::vector<NamingStyle> allNamingStyles() {
    std::vector<NamingStyle> styles;
    for (const auto& [style, name] : styleNames()) styles.push_back(style);
    return styles;
}

std::string namingStyleName(NamingStyle style) {
    for (const auto& [s, name] : styleNames())
        if (s == style) return name;
    return "suffix_underscore";
}

NamingStyle parseNamingStyle(const std::string& name) {
    std::string key = lower(name);
    std::replace(key.begin(), key.end(), '-', '_');
    std::string known;
    for (NamingStyle s : allNamingStyles()) {
        if (key == namingStyleName(s)) return s;
        known += (known.empty() ? "" : ", ") + namingStyleName(s);
    }
    throw InputError("<input>", "unknown joint naming style '" + name + "' (one of: " + known + ")");
}

std::string renamedJoint(const std::string& name, NamingStyle style) {
    const ParsedName p = parseName(name);
    if (p.words.empty()) return name;
    const bool left = p.side == Side::Left, sided = p.side != Side::None;
    const std::string snake = joined(p.words, "_");
    switch (style) {
        case NamingStyle::SuffixUnderscore:
            return sided ? snake + (left ? "_L" : "_R") : snake;
        case NamingStyle::PrefixLower:
            return sided ? (left ? "l_" : "r_") + snake : snake;
        case NamingStyle::SuffixDot:
            return sided ? capitalized(snake) + (left ? ".L" : ".R") : capitalized(snake);
        case NamingStyle::Rigify:
            return sided ? snake + (left ? ".L.01" : ".R.01") : snake;
        case NamingStyle::LeftRightWord:
            return (sided ? (left ? "Left" : "Right") : "") + camel(p.words);
        case NamingStyle::Mixamo:
            return "mixamorig:" + std::string(sided ? (left ? "Left" : "Right") : "") + camel(p.words);
        case NamingStyle::Biped:
            return "Bip01 " + std::string(sided ? (left ? "L " : "R ") : "") + camel(p.words);
    }
    return name;
}

Character renameJoints(const Character& character, NamingStyle style) {
    Character out = character;
    std::set<std::string> taken;
    for (Joint& j : out.skeleton.joints) {
        const std::string base = renamedJoint(j.name, style);
        std::string n = base;
        for (int k = 2; taken.count(n); ++k) n = base + "_" + std::to_string(k);
        taken.insert(n);
        j.name = n;
    }
    return out;
}

}  // namespace rt
