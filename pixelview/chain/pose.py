"""A pose of the loaded scene as a value (issue 25 item 2): which clip, at what time, with the
root's motion kept or removed, and the world box the camera frames. It is passed with a render
request (``RenderRequest.pose``, ``previous_pose`` for motion vectors); the loaded ``Scene`` is
never changed by it: the pipeline resolves a pose to posed items (``scene.animation.pose``, new
items sharing the loaded vertex arrays) and keeps the GPU copy of the last one it drew (a cache
it owns: drawing the same pose again uploads nothing)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene.animation import pose as posed


@dataclass(frozen=True)
class Pose:
    """``animation``: the clip (an index of ``scene.animations``; None: the rest pose); ``t``:
    seconds into it; ``in_place``: the root's horizontal motion removed (docs/animation.md);
    ``framing``: the world AABB (2 x 3) the camera frames, None: the clip's bounds over its
    whole duration (the rest pose: the scene's bounds)."""

    animation: int | None = None
    t: float = 0.0
    in_place: bool = False
    framing: tuple | None = None

    def __post_init__(self) -> None:
        if self.framing is not None:
            b = np.asarray(self.framing, np.float64).reshape(2, 3)
            object.__setattr__(self, "framing", tuple(tuple(float(v) for v in r) for r in b))
        object.__setattr__(self, "t", float(self.t))

    @property
    def rest(self) -> bool:
        return self.animation is None

    def framing_array(self) -> np.ndarray | None:
        return None if self.framing is None else np.array(self.framing, np.float64)


#: the scene as loaded
REST = Pose()


class PoseCache:
    """What a pipeline keeps of poses (it owns this): which pose its ``SceneGPU`` holds, and the
    posed items of the last few poses it resolved (a motion-vector frame needs the previous
    one's too)."""

    KEEP = 4

    def __init__(self) -> None:
        self._applied = None          # (id of the SceneGPU, Pose) on the GPU
        self._items: dict = {}

    def reset(self, sc=None) -> None:
        """A new scene ``sc``: its upload is the rest pose, framed by its bounds."""
        self._applied = None if sc is None else (id(sc), REST)
        self._items.clear()

    def items(self, sc, pose: Pose) -> list:
        """The items of ``sc``'s loaded scene in ``pose`` (new items; the scene is unchanged)."""
        key = (id(sc), pose.animation, pose.t, pose.in_place)
        got = self._items.pop(key, None)
        if got is None:
            got = posed(sc.scene, pose.animation, pose.t, in_place=pose.in_place,
                        bounds=False).items
        self._items[key] = got
        while len(self._items) > self.KEEP:
            self._items.pop(next(iter(self._items)))
        return got

    def apply(self, sc, pose: Pose, clip_bounds) -> None:
        """Put ``pose`` on ``sc`` (transforms, joint matrices, morph weights and the framing;
        no vertex data) unless it holds it already; ``clip_bounds(animation, in_place)``: the
        clip's (AABB, displacement)."""
        if sc is None or self._applied == (id(sc), pose):
            return
        if pose.framing is not None:
            sc.frame(pose.framing_array())
        elif pose.rest:
            sc.frame(sc.scene.bounds())
        else:
            sc.frame(clip_bounds(pose.animation, pose.in_place)[0])
        sc.pose(self.items(sc, pose), rest=pose.rest)
        self._applied = (id(sc), pose)
