"""A pose of the loaded scene as a value (issue 25 item 2): which clip, at what time, with the
root's motion kept or removed, and the world box the camera frames. It is passed with a render
request (``RenderRequest.pose``, ``previous_pose`` for motion vectors); the loaded ``Scene`` is
never changed by it (its data classes are frozen): the pipeline's ``PoseCache`` owns a
``scene.animation.Poser`` of the loaded scene (its pose tables and clip bounds), resolves a pose
to posed items (new items sharing the loaded vertex arrays) and keeps the GPU copy of the last
one it drew (drawing the same pose again uploads nothing)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene.animation import Poser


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
    """What a pipeline keeps of poses (it owns this): the ``Poser`` of its loaded scene (the
    pose tables and each clip's bounds), which pose its ``SceneGPU`` holds, and the posed items
    of the last few poses it resolved (a motion-vector frame needs the previous one's too)."""

    KEEP = 4

    def __init__(self) -> None:
        self._applied = None          # (id of the SceneGPU, Pose) on the GPU
        self._items: dict = {}
        self._poser: Poser | None = None

    def reset(self, sc=None) -> None:
        """A new scene ``sc``: its upload is the rest pose, framed by its bounds."""
        self._applied = None if sc is None else (id(sc), REST)
        self._items.clear()
        self._poser = None if sc is None else Poser(sc.scene)

    def poser(self, sc) -> Poser:
        """The ``Poser`` of ``sc``'s loaded scene."""
        if self._poser is None or self._poser.scene is not sc.scene:
            self._poser = Poser(sc.scene)
            self._items.clear()
        return self._poser

    def clip_bounds(self, sc, animation: int, in_place: bool = False):
        """(world AABB over the whole clip, largest vertex displacement in it) of ``sc``'s
        loaded scene's clip ``animation``, made once per clip (the ``Poser`` keeps them)."""
        return self.poser(sc).clip_bounds(animation, in_place)

    def items(self, sc, pose: Pose) -> list:
        """The items of ``sc``'s loaded scene in ``pose`` (new items; the scene is unchanged)."""
        poser = self.poser(sc)
        key = (id(sc), pose.animation, pose.t, pose.in_place)
        got = self._items.pop(key, None)
        if got is None:
            got = poser.pose(pose.animation, pose.t, in_place=pose.in_place, bounds=False).items
        self._items[key] = got
        while len(self._items) > self.KEEP:
            self._items.pop(next(iter(self._items)))
        return got

    def apply(self, sc, pose: Pose) -> None:
        """Put ``pose`` on ``sc`` (transforms, joint matrices, morph weights and the framing;
        no vertex data) unless it holds it already."""
        if sc is None or self._applied == (id(sc), pose):
            return
        if pose.framing is not None:
            sc.frame(pose.framing_array())
        elif pose.rest:
            sc.frame(sc.scene.bounds())
        else:
            sc.frame(self.clip_bounds(sc, pose.animation, pose.in_place)[0])
        sc.pose(self.items(sc, pose), rest=pose.rest)
        self._applied = (id(sc), pose)
