"""A meshcat "window" that records the scene instead of sending it to a server.

``meshcat.Visualizer(window=SceneRecorder())`` is a complete visualizer that needs no server:
everything drawn into it is kept, and its ``static_html()`` is a page that opens from disk.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from coopik.exceptions import VizError
from coopik.viz.codec import import_meshcat
from coopik.viz.page import replay_page

if TYPE_CHECKING:
    import meshcat

__all__ = ["SceneRecorder", "offline_visualizer"]


def _path_key(path: str) -> tuple[str, ...]:
    return tuple(p for p in path.split("/") if p)


class _Node:
    __slots__ = ("object", "properties", "transform")

    def __init__(self) -> None:
        self.object: dict | None = None
        self.properties: dict[str, dict] = {}
        self.transform: dict | None = None


class SceneRecorder:
    """A meshcat "window" that keeps the scene instead of sending it to a server.

    It mirrors what meshcat's server stores (the last object, properties and transform of
    every path, and the last animation), so the page it builds shows the same scene a browser
    connected to a server would.

    Attributes:
        legend: HTML of the legend the page shows (set by a coopik scene drawn into it).
        notes: HTML of one line per animation frame, shown above the legend as it plays.
        points: the path point each animation frame shows, when the animation leaves points
            out (None: frame k is point k); ``#frame=K`` in the page's URL means point K.
    """

    web_url = None

    def __init__(self) -> None:
        self.nodes: dict[tuple[str, ...], _Node] = {}
        self.animation: dict | None = None
        self.legend = ""
        self.notes: list[str] = []
        self.points: list[int] | None = None

    def send(self, command: Any) -> None:
        """Keep a meshcat command (what a window would send to its server)."""
        data = command.lower()
        kind = data["type"]
        key = _path_key(data.get("path", ""))
        if kind == "set_animation":
            self.animation = data
        elif kind == "delete":
            if not key:
                self.nodes.clear()
                self.animation = None
            else:
                for k in [k for k in self.nodes if k[: len(key)] == key]:
                    del self.nodes[k]
        else:
            node = self.nodes.setdefault(key, _Node())
            if kind == "set_object":
                node.object = data
                node.properties = {}  # as meshcat's server does: a new object starts afresh
            elif kind == "set_property":
                node.properties[data["property"]] = data
            elif kind == "set_transform":
                node.transform = data

    def commands(self) -> list[dict]:
        """The scene as an ordered command list: objects, properties, transforms, animation."""
        out: list[dict] = []
        for node in self.nodes.values():
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties.values())
            if node.transform is not None:
                out.append(node.transform)
        if self.animation is not None:
            out.append(self.animation)
        return out

    def get_scene(self, start_time: float | None = None, title: str = "meshcat") -> str:
        """The page showing the scene, paused at ``start_time`` [s] of the animation if given."""
        return replay_page(
            self.commands(),
            start_time=start_time,
            title=title,
            legend=self.legend,
            notes=self.notes,
            points=self.points,
        )

    def open(self) -> SceneRecorder:
        """Refuse: there is no server page to open."""
        raise VizError("an offline visualizer has no server to open; write static_html() to a file instead")

    def wait(self) -> str:
        """Return at once: no browser needs to connect."""
        return "offline"


def offline_visualizer() -> meshcat.Visualizer:
    """A meshcat :class:`~meshcat.Visualizer` that needs no server.

    Everything drawn into it is recorded; its ``static_html()`` returns a self-contained page
    (meshcat's viewer script inlined) that opens from disk.
    """
    return import_meshcat().Visualizer(window=SceneRecorder())
