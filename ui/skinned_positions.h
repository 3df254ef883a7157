#pragma once
// Playback skinning on the CPU, straight into the viewport's own vertex array (no per-frame allocations).
#include <vector>

#include "core/mesh/character.h"

namespace rt::ui {

/// A character's bind positions and weights flattened in display order (its meshes concatenated, as the
/// viewport shows them), posed each frame by linear blend skinning into a caller's float buffer.
class SkinnedPositions {
public:
    /// Flattens `character` (weights as skinMesh reads them; meshes without a skin keep their bind positions).
    void build(const Character& character);
    /// True when built from `character` as it is now (same object and vertex count).
    bool isBuiltFor(const Character& character) const {
        return m_source == &character && m_vertexCount == character.vertexCount();
    }
    int vertexCount() const { return m_vertexCount; }
    /// Forgets the character (the next isBuiltFor is false): call when it may have been replaced.
    void invalidate() { m_source = nullptr; }
    /// Positions at `clip`'s `seconds` (clip -1: the bind pose) into `out`: #vertexCount × 3 floats, row-major
    /// (a vtkFloatArray's layout). Same result as poseCharacter, in single precision.
    void pose(const Character& character, int clip, double seconds, float* out) const;

private:
    const Character* m_source = nullptr;
    int m_vertexCount = 0;
    std::vector<float> m_bind;     // #n×3
    std::vector<int> m_first;      // #n+1 offsets into m_joint / m_weight
    std::vector<int> m_joint;
    std::vector<float> m_weight;
    mutable std::vector<float> m_skin;  // per joint a 3×4 row-major matrix (global × inverse bind)
};

}  // namespace rt::ui
