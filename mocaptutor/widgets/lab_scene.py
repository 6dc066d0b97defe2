"""The script lab's 3D view: a :class:`~mocaptutor.widgets.scene.Scene` whose virtual markers
change as the script is written, with faint tripods at the true joints.

A :class:`Scene` sizes its buffers once, for the markers it is built with. While a student
types, markers appear (and disappear) with every edit, so :class:`LabScene` keeps a fixed
number of tripod *slots* (``capacity``) and hands them to the markers of each new state, in
order of creation; a slot without a marker draws nothing. Label sprites are pooled the same
way. No widget is created after construction, so typing never makes the browser build views.

With a truth (a synthetic performer's), every true joint that the script also makes is drawn
as a second, faint tripod, so the student sees how far their joint is from the real one.
"""
from __future__ import annotations

import numpy as np

from .data import MotionData
from .scene import AXIS_COLOURS, Scene, tripod_segments

__all__ = ["LabScene", "truth_data"]

_SLOT = "\u2009slot{}"  # placeholder names no script can write (a thin space is not a name character)


def truth_data(truth, units=None, up="y") -> MotionData:
    """The true joints as a :class:`MotionData` (positions and frames), turned for display.

    Parameters
    ----------
    truth : mocaptutor.synth.Truth
    units : str, optional
        Length unit to convert to (the result's).
    up : {"y", "z"}
    """
    if units and hasattr(truth, "to_units"):
        truth = truth.to_units(units)
    names = list(truth.names)
    return MotionData(positions={n: truth.position(n) for n in names},
                      orientations={n: truth.orientation(n) for n in names},
                      rate=float(getattr(truth, "rate", 100.0)), units=units).to_display(up)


class LabScene(Scene):
    """A scene for a script being written (see the module text).

    Parameters
    ----------
    data : MotionData
        The first state (its virtual markers may be none at all).
    capacity : int
        Most virtual markers shown at once (the first ``capacity`` made).
    truth : MotionData, optional
        True joints (:func:`truth_data`), drawn faintly for the markers of the same name.
    **kwargs
        Passed to :class:`Scene` (``frame``, ``width``, ``height``, ...); ``names`` is
        ignored (the slots take its place). ``labels``: the captured markers whose names
        always show (default none); the virtual markers' names always show, and the other
        captured markers' names show under the mouse or with the "all labels" toggle.

    Attributes
    ----------
    shown : list of str
        The virtual markers drawn now, in order of creation.
    truth_tripods : pythreejs.LineSegments
    """

    def __init__(self, data: MotionData, capacity=64, truth=None, names=None, **kwargs):
        import pythreejs as p3

        self.capacity = int(capacity)
        self._slots = [_SLOT.format(i) for i in range(self.capacity)]
        self.shown = []
        self._ready = False
        labels = kwargs.pop("labels", None)
        #: captured markers whose names always show; the student's own markers always do, and
        #: every other name shows under the mouse or with the "all labels" toggle
        self.named_real = [] if labels is None else [str(n) for n in labels]
        super().__init__(data, names=list(self._slots), labels=self.named_real + self._slots, **kwargs)
        self.named_labels = [n for n in self.named_real if n in self.real_names]
        self._real_labels = {k: v for k, v in self.label_sprites.items() if k not in self._slots}
        self._pool = [self.label_sprites[s] for s in self._slots if s in self.label_sprites]
        for sprite in self._pool:
            sprite.visible = False
        self.label_sprites = dict(self._real_labels)
        # --- the truth: one more geometry, faint ------------------------------------------
        self.truth = truth
        self._truth_names = list(truth.names) if truth is not None else []
        t = max(len(self._truth_names), 1)
        colours = np.tile(np.repeat(AXIS_COLOURS, 2, axis=0), (t, 1)).astype(np.float32)
        self._truth_pos = p3.BufferAttribute(array=np.zeros((t * 6, 3), np.float32), normalized=False)
        self.truth_tripods = p3.LineSegments(
            geometry=p3.BufferGeometry(attributes={
                "position": self._truth_pos,
                "color": p3.BufferAttribute(array=colours, normalized=False)}),
            material=p3.LineBasicMaterial(vertexColors="VertexColors", linewidth=1,
                                          transparent=True, opacity=0.3),
            frustumCulled=False,
        )
        self.scene.children = (*self.scene.children, self.truth_tripods)
        self._ready = True
        self.update(data, frame=self.frame)

    def update(self, data: MotionData, frame=None, highlight=None):
        """Show a new state; its virtual markers may differ from the last one's."""
        if not getattr(self, "_ready", False):  # Scene.__init__ draws its first state
            return super().update(data, frame=frame, highlight=highlight)
        shown = list(data.names)[: self.capacity]
        self.names = shown + self._slots[len(shown):]
        labels = dict(self._real_labels)
        h = 0.035 * self.size
        for name, sprite in zip(shown, self._pool):
            tex = sprite.material.map
            if tex.string != name:
                tex.string = name
                sprite.scale = (h * max(len(name), 2) * 0.6, h, 1.0)
                self._label_at.pop(name, None)
            labels[name] = sprite
        for sprite in self._pool[len(shown):]:
            if sprite.visible:
                sprite.visible = False
        if shown != self.shown:  # a slot's label now belongs to another marker
            self._label_at = {k: v for k, v in self._label_at.items() if k in self._real_labels}
        self.label_sprites = labels
        self.named_labels = [n for n in self.named_real if n in self.real_names] + shown
        self.shown = shown
        return super().update(data, frame=frame, highlight=highlight)

    def truth_buffer(self, frame) -> np.ndarray:
        """Vertices of the true tripods at ``frame``, shape (T*6, 3): joints the script does
        not make are collapsed (not drawn)."""
        i = int(frame)
        made = set(self.shown)
        t = max(len(self._truth_names), 1)
        pos = np.full((t, 3), np.nan)
        rot = np.full((t, 3, 3), np.nan)
        for n, name in enumerate(self._truth_names):
            if name in made:
                pos[n] = self.truth.positions[name][i]
                rot[n] = self.truth.orientations[name][i]
        return tripod_segments(pos[None], rot[None], self.tripod_size, self._park)[0]

    def set_frame(self, frame, _count=True):
        super().set_frame(frame, _count=_count)
        if getattr(self, "_ready", False) and self.truth is not None and self.n_frames:
            self._truth_pos.array = self.truth_buffer(self.frame)

    def buffers(self):
        out = super().buffers()
        out["truth"] = np.asarray(self._truth_pos.array)
        return out
