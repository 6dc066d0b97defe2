"""A pythreejs scene of one trial: markers, tripods, bones and the floor.

Drawn in the chapter's axes (section 13.5): +Y up, the floor in the X-Z plane,
+Z backwards, +X to the performer's right.

- real (captured) markers: small round points, with optional text labels;
- virtual markers: RGB tripods, the x axis red, y green and z blue;
- bones: grey lines from the parent joint to the child joint;
- a floor grid, OrbitControls and a camera that frames the subject.

All tripods share one ``BufferGeometry`` and all bones another. Changing the
frame or the data only replaces the arrays of those geometries (and moves the
label sprites); no widget is created after construction, so a slider can move
the scene as often as it likes without the browser building new views.
"""
from __future__ import annotations

import time

import numpy as np

from .data import MotionData

__all__ = ["Scene", "tripod_segments", "bone_segments", "AXIS_COLOURS"]

#: Colours of the x, y and z axes of a tripod (red, green, blue).
AXIS_COLOURS = np.array([[0.9, 0.1, 0.1], [0.1, 0.7, 0.1], [0.1, 0.2, 0.95]], dtype=np.float32)

_MARKER_COLOUR = "#303030"
_BONE_COLOUR = "#8a8a8a"
_HIGHLIGHT_COLOUR = "#ff9900"
_BACKGROUND = "#fafafa"


def _park(points, fallback):
    """Replace non-finite rows of ``points`` (..., 3) by ``fallback`` (3,)."""
    bad = ~np.all(np.isfinite(points), axis=-1)
    if np.any(bad):
        points = points.copy()
        points[bad] = fallback
    return points


def tripod_segments(positions, orientations, size, park=(0.0, 0.0, 0.0)):
    """Line-segment vertices of tripods for every frame.

    Parameters
    ----------
    positions : ndarray, shape (F, M, 3)
        Origins of M tripods.
    orientations : ndarray, shape (F, M, 3, 3)
        Columns are the tripods' unit x, y, z axes.
    size : float
        Length of every axis, in the units of ``positions``.
    park : array_like, shape (3,)
        Where a tripod with no finite origin is collapsed to (it then draws nothing).

    Returns
    -------
    ndarray, shape (F, M * 6, 3), float32
        For each tripod, the segments origin->x end, origin->y end,
        origin->z end. A tripod whose orientation is undefined (NaN) is
        collapsed onto its origin.
    """
    p = np.asarray(positions, dtype=float)
    r = np.asarray(orientations, dtype=float)
    f, m = p.shape[:2]
    p = _park(p, np.asarray(park, dtype=float))
    seg = np.empty((f, m, 3, 2, 3), dtype=np.float32)
    seg[:, :, :, 0, :] = p[:, :, None, :]
    # end of axis a = origin + size * column a of R: (F, M, xyz, axis) -> (F, M, axis, xyz)
    np.multiply(np.swapaxes(r, -1, -2), size, out=seg[:, :, :, 1, :], casting="same_kind")
    seg[:, :, :, 1, :] += seg[:, :, :, 0, :]
    ends = seg[:, :, :, 1, :]
    bad = ~np.isfinite(ends)
    if bad.any():  # an undefined axis collapses onto the origin
        bad = bad.any(axis=-1)
        ends[bad] = seg[:, :, :, 0, :][bad]
    return seg.reshape(f, m * 6, 3)


def bone_segments(parents, children, park=(0.0, 0.0, 0.0)):
    """Line-segment vertices of bones for every frame.

    Parameters
    ----------
    parents, children : ndarray, shape (F, B, 3)
        Positions of the two ends of B bones.
    park : array_like, shape (3,)
        Where a bone with a non-finite end is collapsed to.

    Returns
    -------
    ndarray, shape (F, B * 2, 3), float32
    """
    a = np.asarray(parents, dtype=float)
    b = np.asarray(children, dtype=float)
    f, n = a.shape[:2]
    seg = np.empty((f, n, 2, 3), dtype=np.float32)
    seg[:, :, 0] = a
    seg[:, :, 1] = b
    bad = ~np.all(np.isfinite(seg), axis=(-1, -2))
    if np.any(bad):
        seg[bad] = np.asarray(park, dtype=np.float32)
    return seg.reshape(f, n * 2, 3)


def _disc_texture(p3, n=32):
    """A white disc with soft alpha on a transparent square: round points."""
    yy, xx = np.mgrid[0:n, 0:n]
    d = np.hypot(xx - (n - 1) / 2, yy - (n - 1) / 2) / (n / 2)
    img = np.zeros((n, n, 4), dtype=np.uint8)
    img[..., :3] = 255
    img[..., 3] = np.clip((1.0 - d) * 4 * 255, 0, 255).astype(np.uint8)
    # a darker rim so the point reads as a small sphere
    img[..., :3] = np.clip(255 * (1.15 - 0.5 * d), 0, 255).astype(np.uint8)[..., None]
    return p3.DataTexture(data=img, format="RGBAFormat", type="UnsignedByteType",
                          magFilter="LinearFilter", minFilter="LinearFilter")


def _ring_texture(p3, n=64, width=0.07):
    """An orange ring (thin, transparent inside and out) for the highlight sprite."""
    yy, xx = np.mgrid[0:n, 0:n]
    d = np.hypot(xx - (n - 1) / 2, yy - (n - 1) / 2) / (n / 2)   # 0 centre, 1 edge
    img = np.zeros((n, n, 4), dtype=np.uint8)
    img[..., :3] = (255, 153, 0)
    alpha = np.clip(1.0 - np.abs(d - (1.0 - 1.5 * width)) / width, 0.0, 1.0)
    img[..., 3] = (255 * alpha).astype(np.uint8)
    return p3.DataTexture(data=img, format="RGBAFormat", type="UnsignedByteType",
                          magFilter="LinearFilter", minFilter="LinearFilter")


def _fill_gaps(series):
    """Replace non-finite rows of an (F, 3) series by the nearest finite row before (or after)."""
    ok = np.all(np.isfinite(series), axis=1)
    if ok.all() or not ok.any():
        return np.where(np.isfinite(series), series, 0.0)
    idx = np.where(ok, np.arange(len(series)), 0)
    np.maximum.accumulate(idx, out=idx)
    idx[: np.argmax(ok)] = np.argmax(ok)
    return series[idx]


class Scene:
    """Interactive 3D view of a :class:`MotionData`.

    Parameters
    ----------
    data : MotionData
        What to draw. Later data passed to :meth:`update` may hold fewer virtual
        markers (e.g. the state after command k), never other ones: the buffers
        are sized once for ``data.names`` (or ``names``).
    names : list of str, optional
        Every virtual marker that may appear; defaults to ``data.names``.
    frame : int
        First frame shown.
    width, height : int
        Size of the canvas in pixels.
    tripod_size : float, optional
        Axis length in data units. Default: a share of the view, so that tripods look
        alike whether the view shows a whole body (12 % of its size), one joint close up
        (8.5 % of the body, at half the distance) or a few tripods on their own (35 % of
        their spread, and the camera frames them axes included).
    labels : {"auto", "all", "virtual", "real", None} or list of str
        Which markers get a text label. ``"auto"`` labels all of them when
        there are at most 40, else only the virtual ones. A list names the markers
        a lesson talks about: only those are labelled, and every other marker's label
        shows while the mouse is over it, or all of them with :meth:`show_all_labels`.
    marker_size : float, optional
        Diameter of the real markers in data units; default 2.5 % of the size.
    follow : bool
        Keep the performer in view: the camera and its orbit centre move with
        the performer (across the floor, not up and down) as the frame
        changes. The student's own orbiting and zooming are kept.
    focus : str, optional
        A marker (virtual or captured) the lesson is about: the camera aims at it
        from closer up, and follows it.
    planes : list of tuple of 3 str, optional
        Triangles to draw between three markers each, translucent (e.g. the leg plane
        ``("RHIP", "RKNE", "RANK")`` of section 13.5.2, Figure 13.4).
    view : {"front-right", "right"} or array_like of 3 float
        Where the camera starts, seen from what it looks at: in front of and to the right
        of the performer (default; the chapter's performer faces -Z), from the performer's
        own right side (``"right"``, the view of a knee bending; it follows the ``root``
        marker's axes, so it works whichever way a real performer walks), or a direction
        in the chapter's axes.

    Attributes
    ----------
    renderer : pythreejs.Renderer
        The widget to display.
    tripods, bones, markers : pythreejs.LineSegments, pythreejs.LineSegments, pythreejs.Points
    highlight_mesh : pythreejs.Sprite
        A thin orange ring around the highlighted marker, wider than its
        tripod so that it never hides it.
    camera : pythreejs.PerspectiveCamera
        Starts in front of and to the right of the performer at the first
        frame, at a distance that shows the whole body.
    counters : dict of str to int
        ``frame_updates``, ``data_updates``.
    timings : dict of str to float
        Seconds spent in the last ``prepare`` (array building) and ``send``
        (assigning buffers).
    """

    def __init__(self, data: MotionData, names=None, frame=0, width=640, height=480,
                 tripod_size=None, labels="auto", marker_size=None, follow=True, focus=None,
                 planes=None, view="front-right"):
        import pythreejs as p3

        self._p3 = p3
        self.names = list(names) if names is not None else list(data.names)
        self.real_names = list(data.real)
        self.bone_pairs = list(data.bones)
        self.centre, self.travel, self.floor = data.extent()
        self.size = data.body_size()
        self.focus = focus if focus in (*self.names, *self.real_names) else None
        if focus is not None and self.focus is None:
            raise KeyError(f"focus {focus!r} is not a marker of the scene; it has "
                           f"{', '.join([*self.names, *self.real_names][:12])} ...")
        # the camera's distance from the point it looks at (the whole subject, one joint, or a
        # few tripods on their own), and tripods a fixed share of the view at that distance
        markerless = not self.real_names
        if tripod_size:
            self.tripod_size = float(tripod_size)
        elif markerless:
            self.tripod_size = 0.35 * self.size
        else:
            self.tripod_size = (0.085 if self.focus else 0.117) * self.size
        if markerless:       # only tripods: frame them, axes included
            self.distance = 1.25 * (self.size + 2.0 * self.tripod_size)
        else:
            self.distance = (1.3 if self.focus else 2.6) * self.size
        self.marker_size = float(marker_size) if marker_size else 0.05 * self.size
        self.counters = {"frame_updates": 0, "data_updates": 0}
        self.timings = {"prepare": 0.0, "send": 0.0}
        self.frame = 0
        self.follow = bool(follow)
        self.highlighted = None
        park = np.array([self.centre[0], self.floor, self.centre[2]])
        self._park = park

        m, b, n = len(self.names), len(self.bone_pairs), len(self.real_names)
        # --- tripods: one geometry, fixed size (M * 6 vertices) -------------
        colours = np.tile(np.repeat(AXIS_COLOURS, 2, axis=0), (max(m, 1), 1))
        self._tripod_pos = p3.BufferAttribute(array=np.zeros((max(m, 1) * 6, 3), np.float32),
                                              normalized=False)
        tri_geom = p3.BufferGeometry(attributes={
            "position": self._tripod_pos,
            "color": p3.BufferAttribute(array=colours.astype(np.float32), normalized=False),
        })
        self.tripods = p3.LineSegments(
            geometry=tri_geom,
            material=p3.LineBasicMaterial(vertexColors="VertexColors", linewidth=2),
            frustumCulled=False,
        )
        # --- bones: one geometry (B * 2 vertices) --------------------------
        self._bone_pos = p3.BufferAttribute(array=np.zeros((max(b, 1) * 2, 3), np.float32),
                                            normalized=False)
        self.bones = p3.LineSegments(
            geometry=p3.BufferGeometry(attributes={"position": self._bone_pos}),
            material=p3.LineBasicMaterial(color=_BONE_COLOUR, linewidth=3),
            frustumCulled=False,
        )
        # --- real markers: one Points geometry ------------------------------
        self._marker_pos = p3.BufferAttribute(array=np.zeros((max(n, 1), 3), np.float32),
                                              normalized=False)
        self.markers = p3.Points(
            geometry=p3.BufferGeometry(attributes={"position": self._marker_pos}),
            material=p3.PointsMaterial(color=_MARKER_COLOUR, size=self.marker_size,
                                       sizeAttenuation=True, map=_disc_texture(p3),
                                       transparent=True, alphaTest=0.3),
            frustumCulled=False,
        )
        # --- highlight of the marker the current command made ----------------
        # a ring that faces the camera, drawn around (not over) the tripod
        ring = 3.0 * self.tripod_size
        self.highlight_mesh = p3.Sprite(
            material=p3.SpriteMaterial(map=_ring_texture(p3), transparent=True,
                                       depthTest=False, sizeAttenuation=True),
            scale=(ring, ring, 1.0),
            visible=False,
        )
        # --- labels -----------------------------------------------------------
        if labels == "auto":
            labels = "all" if n + m <= 40 else "virtual"
        if isinstance(labels, (list, tuple, set)):
            self.named_labels = [k for k in labels if k in (*self.names, *self.real_names)]
            wanted = self.real_names + self.names
        else:
            wanted = {"all": self.real_names + self.names, "virtual": self.names,
                      "real": self.real_names}.get(labels, [])
            self.named_labels = list(wanted)
        self.all_labels = False
        self.hovered = None
        self.label_sprites = {}
        self._label_at = {}
        for name in wanted:
            virtual = name in self.names
            tex = p3.TextTexture(string=name, color="#1f3f8f" if virtual else "#505050",
                                 size=48, squareTexture=False)
            h = 0.035 * self.size
            sprite = p3.Sprite(
                material=p3.SpriteMaterial(map=tex, transparent=True, depthTest=False,
                                           sizeAttenuation=True),
                scale=(h * max(len(name), 2) * 0.6, h, 1.0),
            )
            self.label_sprites[name] = sprite
        # --- translucent triangles (planes) between three markers -------------
        self.plane_corners = [tuple(p) for p in (planes or ())]
        for corners in self.plane_corners:
            unknown = [c for c in corners if c not in (*self.names, *self.real_names)]
            if len(corners) != 3 or unknown:
                raise KeyError(f"a plane needs three markers of the scene, not {corners!r}")
        self._plane_pos = p3.BufferAttribute(
            array=np.zeros((max(len(self.plane_corners), 1) * 3, 3), np.float32), normalized=False)
        self.planes = p3.Mesh(
            geometry=p3.BufferGeometry(attributes={"position": self._plane_pos}),
            material=p3.MeshBasicMaterial(color="#f0a030", transparent=True, opacity=0.35,
                                          side="DoubleSide", depthWrite=False),
            frustumCulled=False, visible=bool(self.plane_corners),
        )
        # --- floor and camera ----------------------------------------------
        span = max(self.travel, self.size)
        grid_size = float(10 ** np.ceil(np.log10(1.5 * span)))
        if grid_size > 3 * span:
            grid_size /= 2
        self.grid = p3.GridHelper(size=grid_size, divisions=20, colorCenterLine="#9a9a9a",
                                  colorGrid="#d0d0d0",
                                  position=(float(self.centre[0]), self.floor,
                                            float(self.centre[2])))
        # the lab's axes, in a corner of the floor
        self.axes = p3.AxesHelper(size=0.15 * self.size,
                                  position=(float(self.centre[0] - 0.6 * self.size),
                                            self.floor, float(self.centre[2] + 0.6 * self.size)))
        # the camera frames the performer (not the whole walk) at the first frame: the
        # middle of the body, from the front-right (the performer faces -Z)
        self._centres = (self._focus_centres(data) if self.focus
                         else self._performer_centres(data))
        start = int(np.clip(frame, 0, max(len(self._centres) - 1, 0)))
        c = self._centres[start] if len(self._centres) else np.asarray(self.centre, float)
        self._followed = np.array(c, dtype=float)
        d = self.distance
        view = self._view_direction(data, view, start)
        cam_pos = tuple(float(v) for v in c + d * view / np.linalg.norm(view))
        # every material is unlit (basic), so the scene needs no lights
        self.camera = p3.PerspectiveCamera(position=cam_pos, up=(0, 1, 0), fov=40,
                                           aspect=width / height, near=self.size / 100,
                                           far=(self.travel + self.size) * 100)
        self.controls = p3.OrbitControls(controlling=self.camera,
                                         target=tuple(float(v) for v in c))
        self.camera.lookAt(tuple(float(v) for v in c))
        self.scene = p3.Scene(
            children=[self.grid, self.axes, self.planes, self.bones, self.tripods, self.markers,
                      self.highlight_mesh, *self.label_sprites.values(), self.camera],
            background=_BACKGROUND,
        )
        controls = [self.controls]
        self.picker = None
        if len(self.named_labels) < len(self.label_sprites) and n:
            # the other markers' names show while the mouse is over them
            self.picker = p3.Picker(controlling=self.markers, event="mousemove",
                                    pointThreshold=float(self.marker_size))
            self.picker.observe(self._hover, names="index")
            controls.append(self.picker)
        self.renderer = p3.Renderer(scene=self.scene, camera=self.camera,
                                    controls=controls, width=width, height=height,
                                    antialias=True)
        self.update(data, frame=frame)

    # ------------------------------------------------------------------
    def update(self, data: MotionData, frame=None, highlight=None):
        """Show new data (new parameters, or the state after another command).

        Only references to the arrays are kept; the buffers of the shown frame
        are built from them (so an update costs the same for 100 or 100,000 frames).

        Parameters
        ----------
        data : MotionData
            Must have the same frame count; its virtual markers must be among
            ``self.names``. Missing ones are collapsed (not drawn).
        frame : int, optional
            Frame to show; default the current one.
        highlight : str, optional
            Virtual marker to ring (e.g. the one the current command made);
            None: no ring.
        """
        t0 = time.perf_counter()
        self.n_frames = data.n_frames
        self._pos_src = [data.positions.get(k) for k in self.names]
        self._rot_src = [data.orientations.get(k) for k in self.names]
        self._bone_src = [(data.positions.get(p), data.positions.get(c))
                          for c, p in self.bone_pairs]
        self._real_src = [data.real.get(k) for k in self.real_names]
        self._label_src = {name: data.positions.get(name, data.real.get(name))
                           for name in self.label_sprites}
        self._plane_src = [[data.positions.get(c, data.real.get(c)) for c in corners]
                           for corners in self.plane_corners]
        self.highlighted = highlight if highlight in data.positions else None
        self.timings["prepare"] = time.perf_counter() - t0
        self.counters["data_updates"] += 1
        self.set_frame(self.frame if frame is None else frame, _count=False)

    def _performer_centres(self, data):
        """Middle of the performer in every frame, shape (F, 3): the median of the markers
        across the floor, half a body above the floor."""
        arrays = list(data.real.values()) or list(data.positions.values())
        f = data.n_frames
        if not arrays or not f:
            return np.tile(np.asarray(self.centre, float), (f, 1))
        p = np.stack(arrays, axis=1)
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # frames with no marker
            c = np.nanmedian(p, axis=1)
        c = _fill_gaps(c)
        # half a body above the floor; for tripods on their own, half a tripod above them
        c[:, 1] = self.floor + 0.5 * (self.size if data.real else self.tripod_size)
        return c

    @staticmethod
    def _view_direction(data, view, frame):
        """Unit vector from the point looked at towards the camera (display axes)."""
        if isinstance(view, str):
            if view == "front-right":
                return np.array([0.55, 0.25, -0.8])
            if view != "right":
                raise ValueError(f"view must be 'front-right', 'right' or a direction, not {view!r}")
            name = "root" if "root" in data.orientations else next(iter(data.orientations), None)
            R = data.orientations[name][frame] if name is not None else np.full((3, 3), np.nan)
            if not np.all(np.isfinite(R)):
                R = np.eye(3)
            right, front = R[:, 0].copy(), -R[:, 2].copy()
            right[1] = front[1] = 0.0                       # level: across the floor only
            if np.linalg.norm(right) < 1e-6 or np.linalg.norm(front) < 1e-6:
                right, front = np.array([1.0, 0, 0]), np.array([0, 0, -1.0])
            right /= np.linalg.norm(right)
            front /= np.linalg.norm(front)
            v = 0.9 * right + 0.3 * front + np.array([0.0, 0.2, 0.0])
        else:
            v = np.asarray(view, dtype=float)
        n = np.linalg.norm(v)
        if not (v.shape == (3,) and n > 0):
            raise ValueError(f"view must be a non-zero 3-vector, not {view!r}")
        return v / n

    def _focus_centres(self, data):
        """Position of the focus marker in every frame, shape (F, 3) (gaps filled)."""
        p = data.positions.get(self.focus, data.real.get(self.focus))
        return _fill_gaps(np.asarray(p, dtype=float))

    def label_visible(self, name) -> bool:
        """Whether ``name``'s label is shown now: a named one, or all, or under the mouse."""
        return name in self.named_labels or self.all_labels or name == self.hovered

    def show_all_labels(self, show=True):
        """Show every marker's label (True) or only those the lesson names (False)."""
        self.all_labels = bool(show)
        self._place_labels(self.frame)

    def _hover(self, change):
        i = change["new"]
        name = self.real_names[i] if i is not None and 0 <= i < len(self.real_names) else None
        if name != self.hovered:
            self.hovered = name
            self._place_labels(self.frame)

    def _place_labels(self, i):
        above = np.array([0.0, 0.05 * self.size, 0.0])
        below = np.array([0.0, -0.04 * self.size, 0.0])
        for name, sprite in self.label_sprites.items():
            src = self._label_src[name]
            p = src[i] if src is not None else None
            ok = p is not None and bool(np.all(np.isfinite(p))) and self.label_visible(name)
            if ok:
                lift = above if name in self.names else below
                at = tuple(float(v) for v in p + lift)
                if at != self._label_at.get(name):  # unchanged labels send nothing
                    sprite.position = at
                    self._label_at[name] = at
            if sprite.visible != ok:
                sprite.visible = ok

    def plane_buffer(self, frame):
        """Vertices of the planes' triangles at ``frame``, shape (P*3, 3), float32 (a triangle
        with a missing corner collapses to a point)."""
        i = int(frame)
        out = np.zeros((max(len(self.plane_corners), 1) * 3, 3), np.float32)
        for k, srcs in enumerate(self._plane_src):
            tri = np.array([s[i] if s is not None else np.full(3, np.nan) for s in srcs])
            if np.all(np.isfinite(tri)):
                out[3 * k:3 * k + 3] = tri
            else:
                out[3 * k:3 * k + 3] = self._park
        return out

    def _follow(self, i):
        """Move the camera and its orbit centre along with the performer."""
        if not len(self._centres):
            return
        c = self._centres[min(i, len(self._centres) - 1)]
        delta = c - self._followed
        delta[1] = 0.0
        if np.abs(delta).max() < 0.02 * self.size:
            return
        self._followed = self._followed + delta
        self.camera.position = tuple(float(a + b) for a, b in zip(self.camera.position, delta))
        self.controls.target = tuple(float(a + b) for a, b in zip(self.controls.target, delta))

    @staticmethod
    def _rows(series, i, shape):
        """Row ``i`` of each array in ``series`` (NaN for a missing one), stacked."""
        out = np.full((max(len(series), 1), *shape), np.nan)
        for n, a in enumerate(series):
            if a is not None:
                out[n] = a[i]
        return out

    def frame_buffers(self, frame):
        """Vertex arrays of one frame: ``tripods`` (M*6, 3), ``bones`` (B*2, 3), ``markers``
        (N, 3), float32, with undefined markers collapsed (see :func:`tripod_segments`)."""
        i = int(frame)
        pos = self._rows(self._pos_src, i, (3,))
        rot = self._rows(self._rot_src, i, (3, 3))
        tripods = tripod_segments(pos[None], rot[None], self.tripod_size, self._park)[0]
        par = self._rows([p for p, _ in self._bone_src], i, (3,))
        chi = self._rows([c for _, c in self._bone_src], i, (3,))
        bones = bone_segments(par[None], chi[None], self._park)[0]
        markers = _park(self._rows(self._real_src, i, (3,)), self._park).astype(np.float32)
        return {"tripods": tripods, "bones": bones, "markers": markers, "positions": pos}

    def set_frame(self, frame, _count=True):
        """Show frame ``frame`` (0-based) by replacing the buffer arrays in place.

        Parameters
        ----------
        frame : int
        """
        t0 = time.perf_counter()
        i = int(np.clip(frame, 0, max(self.n_frames - 1, 0)))
        self.frame = i
        if self.n_frames:
            buf = self.frame_buffers(i)
            self._tripod_pos.array = buf["tripods"]
            self._bone_pos.array = buf["bones"]
            self._marker_pos.array = buf["markers"]
            self._place_labels(i)
            if self.plane_corners:
                self._plane_pos.array = self.plane_buffer(i)
            h = self.highlighted
            if h is not None:
                p = buf["positions"][self.names.index(h)]
                ok = bool(np.all(np.isfinite(p)))
                if ok:
                    self.highlight_mesh.position = tuple(float(v) for v in p)
                if self.highlight_mesh.visible != ok:
                    self.highlight_mesh.visible = ok
            elif self.highlight_mesh.visible:
                self.highlight_mesh.visible = False
            if self.follow:
                self._follow(i)
        self.timings["send"] = time.perf_counter() - t0
        if _count:
            self.counters["frame_updates"] += 1

    def buffers(self):
        """Arrays currently shown, for tests.

        Returns
        -------
        dict of str to ndarray
            ``tripods`` (M*6, 3), ``bones`` (B*2, 3), ``markers`` (N, 3).
        """
        return {"tripods": np.asarray(self._tripod_pos.array),
                "bones": np.asarray(self._bone_pos.array),
                "markers": np.asarray(self._marker_pos.array),
                "planes": np.asarray(self._plane_pos.array)}

    def _repr_mimebundle_(self, **kwargs):
        return self.renderer._repr_mimebundle_(**kwargs)
