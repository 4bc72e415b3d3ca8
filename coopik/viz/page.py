"""The self-contained HTML page that replays meshcat commands in meshcat's inlined viewer.

The page needs no server: meshcat's viewer script (three.js and friends) is inlined, and the
scene's commands ride along as base64 msgpack, decoded and run in order on load.
"""

from __future__ import annotations

import html as html_lib
import json
import re
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

from coopik.exceptions import InputError, VizError
from coopik.viz.codec import SHARED_GEOMETRY, expand_shared, import_meshcat, pack, share_geometries, unpack

__all__ = ["read_scene", "replay_page"]

_SCENE_ID = "coopik-scene"


@lru_cache(maxsize=1)
def _viewer_script() -> str:
    """Meshcat's bundled viewer (three.js and friends), read once per process."""
    meshcat = import_meshcat()
    path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    if not path.is_file():
        raise VizError(f"meshcat's viewer script is missing: {path} (reinstall meshcat)")
    return path.read_text(encoding="utf-8")


def _notes_script(notes: Sequence[str], fps: float) -> str:
    """A script showing ``notes[k]`` in the legend's box while the animation is at frame k."""
    lines = json.dumps(list(notes)).replace("</", "<\\/")  # no "</script>" inside the script
    return f"""<script>
(function () {{
  var notes = {lines};
  var fps = {float(fps)!r};
  var box = document.getElementById("coopik-note");
  var shown = -1;
  setInterval(function () {{
    if (typeof viewer === "undefined") return;
    var k = Math.min(notes.length - 1, Math.max(0, Math.round(viewer.animator.time * fps)));
    if (k !== shown) {{
      box.innerHTML = notes[k];
      shown = k;
    }}
  }}, 50);
}})();
</script>"""


def replay_page(
    commands: Sequence[dict],
    *,
    start_time: float | None,
    title: str,
    legend: str = "",
    notes: Sequence[str] = (),
    points: Sequence[int] | None = None,
) -> str:
    """One HTML page replaying ``commands`` in meshcat's inlined viewer.

    The commands are decoded and run synchronously, in order (meshcat's own export goes
    through ``fetch`` of data URLs, whose promises may settle out of order), then the
    animation is paused at ``start_time`` [s] if one is given, or at ``#frame=K`` from the URL.

    Args:
        commands: meshcat commands, as a recording keeps them.
        start_time: open paused at this time of the animation [s]; None plays on load.
        title: the page title.
        legend: HTML shown in a box at the bottom left; empty for none.
        notes: HTML of one line per animation frame, shown in the legend's box for the frame
            the animation is at; empty for none.
        points: the path point each animation frame shows (increasing), when the animation
            leaves points out: ``#frame=K`` then opens at the frame of the point nearest K.
            None: frame k is point k.
    """
    blobs = ",\n".join(json.dumps(pack(c)) for c in share_geometries(commands))  # base64: nothing to escape
    start = "null" if start_time is None else repr(float(start_time))
    shown_points = "null" if points is None else json.dumps([int(k) for k in points])
    fps = next((a["clip"]["fps"] for c in commands if c["type"] == "set_animation" for a in c["animations"]), 0)
    legend_box = f'<div id="coopik-legend">\n{legend}\n</div>' if legend else ""
    if notes:
        legend_box = (
            f'<div id="coopik-legend">\n<div id="coopik-note" style="font-weight: bold"></div>\n{legend}\n</div>\n'
            + _notes_script(notes, fps)
        )
    return f"""<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{html_lib.escape(title)}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#coopik-legend {{ position: fixed; left: 8px; bottom: 8px; padding: 4px 8px; font: 12px sans-serif;
  color: #333; background: rgba(255, 255, 255, 0.75); border-radius: 4px; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
{legend_box}
<script type="application/json" id="{_SCENE_ID}">
[
{blobs}
]
</script>
<script>
{_viewer_script()}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  // A geometry sent once serves every object that refers to it by uuid.
  var geometries = {{}};
  var handle = viewer.handle_command.bind(viewer);
  viewer.handle_command = function (cmd) {{
    if (cmd.type === "set_object" && cmd.object && cmd.object.geometries) {{
      cmd.object.geometries = cmd.object.geometries.map(function (g) {{
        if (g.type === "{SHARED_GEOMETRY}") return Object.assign({{}}, geometries[g.geometry], {{uuid: g.uuid}});
        geometries[g.uuid] = g;
        return g;
      }});
    }}
    handle(cmd);
  }};
  var commands = JSON.parse(document.getElementById("{_SCENE_ID}").textContent);
  for (var i = 0; i < commands.length; i++) {{
    var s = atob(commands[i]);
    var bytes = new Uint8Array(s.length);
    for (var j = 0; j < s.length; j++) bytes[j] = s.charCodeAt(j);
    viewer.handle_command_bytearray(bytes);
  }}
  var start = {start};
  var fps = {fps};
  var match = /(?:^|[#&?])frame=(\\d+)/.exec(window.location.hash + "&" + window.location.search.slice(1));
  var points = {shown_points};
  if (match && fps > 0) {{
    var frame = parseInt(match[1], 10);
    if (points !== null) {{
      // the animation frame of the path point nearest the one asked for
      var best = 0;
      for (var f = 1; f < points.length; f++) {{
        if (Math.abs(points[f] - frame) < Math.abs(points[best] - frame)) best = f;
      }}
      frame = best;
    }}
    start = frame / fps;
  }}
  var animator = viewer.animator;
  if (start !== null && animator.actions.length > 0) {{
    // Actions only apply once played: play, seek, then pause, so the scrubber works from here.
    animator.play();
    animator.seek(Math.min(start, animator.duration));
    animator.pause();
    animator.display_progress(Math.min(start, animator.duration));
  }}
}})();
</script>
</body>
</html>
"""


def read_scene(page: str) -> list[dict]:
    """The meshcat commands a page from :func:`~coopik.viz.animation_html` replays, in order.

    Handy to check what an exported file holds without a browser. Typed arrays (vertices,
    faces, animation ``times`` and ``values``) come back as numpy arrays. A mesh the page holds
    once for several objects comes back in each of their commands, as the viewer sees it.

    Raises:
        InputError: ``page`` is not such a page.
    """
    match = re.search(f'<script type="application/json" id="{_SCENE_ID}">(.*?)</script>', page, re.S)
    if match is None:
        raise InputError("not a coopik animation page (no embedded scene)", name="page")
    return expand_shared([unpack(b) for b in json.loads(match.group(1))])
