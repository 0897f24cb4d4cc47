"""Write the test makeups of tests/bank/test_read_svg.py with Inkscape (not run by the tests).

Each makeup is written here as a hand-made source SVG, then opened and saved by Inkscape
(``inkscape SOURCE --actions=...``), so that the committed files are Inkscape's own output:
its namedview, labels, ids and the way it rewrites styles, transforms and shapes. Run it with
Inkscape 1.2 installed (``apt-get install inkscape``): ``python make_files.py``.
"""

import subprocess
import tempfile
from pathlib import Path

HERE = Path(__file__).parent
HEAD = ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
        'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
        'width="52.916667mm" height="66.145833mm" viewBox="0 0 1000 1250">')
FACE = ("M500 120C760 120 880 330 880 600C880 900 720 1160 500 1160C280 1160 120 900 120 600"
        "C120 330 240 120 500 120Z")
BROW = "M230 470C300 420 400 410 455 440C440 470 330 470 240 505Z"
NOSE = "M470 600C470 700 440 740 430 780C470 800 530 800 570 780C560 740 530 700 530 600Z"
MOUTH = "M380 920C440 960 560 960 620 920C580 990 420 990 380 920Z"

SOURCES = {
    # Layers and labels, CSS classes, ellipses, a hidden layer, colour syntaxes.
    "layers_css": f"""{HEAD}
<style>.skin {{ fill: #f3d9c4 }} .ink {{ fill: black }} ellipse.socket {{ fill: #fff }}
#mouth {{ fill: rgb(139, 0, 0) }} path {{ fill-rule: evenodd }}</style>
<g inkscape:groupmode="layer" inkscape:label="face" id="layer_face">
  <path class="skin" d="{FACE}" id="face"/></g>
<g inkscape:groupmode="layer" inkscape:label="sketch" id="layer_sketch" style="display:none">
  <rect x="100" y="100" width="800" height="1000" fill="blue"/></g>
<g inkscape:groupmode="layer" inkscape:label="eyes" id="layer_eyes">
  <ellipse class="socket" cx="340" cy="560" rx="95" ry="55" id="socket_r"/>
  <ellipse class="socket" cx="660" cy="560" rx="95" ry="55" id="socket_l"/>
  <g inkscape:label="pupils" color="#2a1a10" fill="currentColor">
    <circle cx="350" cy="560" r="28" id="eye_r"/><circle cx="650" cy="560" r="28"
    id="eye_l"/></g></g>
<g inkscape:groupmode="layer" inkscape:label="brows" id="layer_brows" class="ink">
  <path d="{BROW}" id="brow_r" inkscape:label="brow"/>
  <path d="{BROW}" transform="matrix(-1 0 0 1 1000 0)" id="brow_l" inkscape:label="brow"/>
</g>
<g inkscape:groupmode="layer" inkscape:label="nose and mouth" id="layer_centre">
  <path d="{NOSE}" fill="crimson" id="nose"/>
  <path d="{MOUTH}" fill="green" id="mouth"/>
  <path d="M420 260h160v120h-160z M460 300h80v40h-80z" fill="#c8102e" id="emblem"/>
</g></svg>""",
    # Transforms of every kind, nested svg with a viewBox, rounded rects.
    "transforms": f"""{HEAD}
<path d="{FACE}" fill="#f4f0e8" id="face"/>
<g transform="translate(500 0) scale(-1 1) translate(-500 0)" id="mirrored" fill="#222">
  <path d="{BROW}" id="brow_mirrored"/></g>
<path d="{BROW}" fill="#222" id="brow"/>
<g transform="rotate(-12 340 560)"><ellipse cx="340" cy="560" rx="90" ry="50"
  fill="#fff" stroke="#111" stroke-width="6" id="socket_r"/></g>
<g transform="rotate(12, 660, 560)"><ellipse cx="660" cy="560" rx="90" ry="50"
  fill="#fff" stroke="#111" stroke-width="6" id="socket_l"/></g>
<rect x="440" y="620" width="120" height="180" rx="40" ry="25" fill="#b22"
  transform="skewX(-8) translate(80 0)" id="nose"/>
<rect x="400" y="900" width="200" height="60" rx="30" fill="#700" transform="skewY(3)"
  id="mouth"/>
<svg x="440" y="220" width="120" height="120" viewBox="0 0 10 10" id="emblem_box">
  <path d="M5 0L10 5L5 10L0 5Z" fill="#d4a017" id="emblem"/></svg>
<svg x="100" y="1050" width="300" height="100" viewBox="0 0 10 10"
  preserveAspectRatio="xMinYMid meet" id="beard_box">
  <circle cx="5" cy="5" r="4" fill="#333" id="beard_dot"/></svg>
<g transform="matrix(0.9 0.1 -0.1 0.9 60 40)"><circle cx="250" cy="800" r="40"
  fill="#e88" id="cheek_r"/></g>
<g transform="translate(700,760) scale(1.5,1)"><circle r="26" fill="#e88" id="cheek_l"/></g>
</svg>""",
    # Symbols and uses written by hand; Inkscape adds a mirrored clone of the brow and eye.
    "clones": f"""{HEAD}
<defs><symbol id="eye_symbol" viewBox="-100 -60 200 120">
  <ellipse rx="95" ry="55" fill="#fff" stroke="#000" stroke-width="5"/>
  <circle r="26" fill="#111"/></symbol></defs>
<g inkscape:groupmode="layer" inkscape:label="face" id="layer_face">
  <path d="{FACE}" fill="#fce3d0" id="face"/></g>
<g inkscape:groupmode="layer" inkscape:label="features" id="layer_features">
  <path d="{BROW}" fill="#111" id="brow_r" inkscape:label="brow"/>
  <use href="#eye_symbol" x="240" y="500" width="200" height="120" id="eye_r"/>
  <use xlink:href="#eye_symbol" x="560" y="500" width="200" height="120" id="eye_l"/>
  <g id="nose_group" fill="#a00"><path d="{NOSE}" id="nose"/></g>
  <use href="#nose_group" transform="translate(0 330) scale(1 0.5)" y="20" id="mouth"
    fill="#600"/>
</g></svg>""",
    # Wrinkle lines as strokes: joins, caps, the miter limit, lines and polylines.
    "strokes": f"""{HEAD}
<path d="{FACE}" fill="#f6e7d7" stroke="#3a2a1a" stroke-width="10" id="face"/>
<g fill="none" stroke="#222" stroke-width="14" id="wrinkles">
  <path d="M380 330Q500 290 620 330" stroke-linecap="round" id="forehead_1"/>
  <path d="M400 380Q500 350 600 380" stroke-linecap="square" id="forehead_2"/>
  <polyline points="250,700 300,760 250,820 300,880" stroke-linejoin="miter" id="cheek_r"/>
  <polyline points="750,700 700,760 750,820 700,880" stroke-linejoin="round" id="cheek_l"/>
  <polyline points="430,1000 500,1030 570,1000" stroke-linejoin="bevel" id="chin"/>
  <polyline points="300,480 500,500 700,480" stroke-linejoin="miter" stroke-miterlimit="1.2"
    stroke-width="20" id="brow_line"/>
  <polyline points="440,620 500,470 560,620" stroke-linejoin="miter" stroke-miterlimit="10"
    stroke-width="10" id="nose_bridge"/>
  <line x1="460" y1="900" x2="540" y2="900" stroke-width="22" stroke-linecap="round"
    id="mouth_line"/>
</g>
<ellipse cx="340" cy="580" rx="80" ry="45" fill="#fff" stroke="#000" stroke-width="8"
  id="socket_r"/>
<ellipse cx="660" cy="580" rx="80" ry="45" fill="#fff" stroke="#000" stroke-width="8"
  stroke-dasharray="none" id="socket_l"/>
<path d="M460 720C480 800 520 800 540 720" fill="#c33" stroke="#611" stroke-width="6"
  stroke-linejoin="round" id="nose"/>
</svg>""",
    # What read_svg reports: a gradient, text, a clip path, a filter.
    "unsupported": f"""{HEAD}
<defs>
  <linearGradient id="skin_gradient"><stop offset="0" stop-color="#f3d9c4"/>
    <stop offset="1" stop-color="#e0b090"/></linearGradient>
  <clipPath id="upper_half"><rect x="0" y="0" width="1000" height="600"/></clipPath>
  <filter id="blur"><feGaussianBlur stdDeviation="4"/></filter>
</defs>
<path d="{FACE}" fill="url(#skin_gradient)" id="face"/>
<path d="{BROW}" fill="#111" id="brow_r"/>
<path d="{BROW}" fill="#111" transform="matrix(-1 0 0 1 1000 0)" id="brow_l"/>
<circle cx="500" cy="300" r="60" fill="#c00" clip-path="url(#upper_half)" id="emblem"/>
<path d="{NOSE}" fill="#a00" filter="url(#blur)" id="nose"/>
<path d="{MOUTH}" fill="#500" id="mouth"/>
<text x="500" y="1220" font-size="40" text-anchor="middle" id="caption">Cao Cao</text>
</svg>""",
}

# Inkscape actions applied before saving: (file, actions).
ACTIONS = {
    "layers_css": "",
    # Every shape to a path: ellipses become Inkscape arcs, rects paths, styles rewritten.
    "layers_css_paths": "select-all:all;object-to-path",
    # Inkscape rotates a circle (it writes its own transform) and a nested svg (it cannot).
    "transforms": ("select-by-id:cheek_r;transform-rotate:25;select-by-id:emblem_box;"
                   "transform-rotate:45;select-clear"),
    "clones": ("select-by-id:brow_r;clone;object-flip-horizontal;"
               "transform-translate:63,0;select-clear"),
    "strokes": "",
    "unsupported": "",
}


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for out, actions in ACTIONS.items():
            source = Path(tmp) / f"{out}.svg"
            source.write_text(SOURCES[out.removesuffix("_paths")], encoding="utf-8")
            steps = f"{actions};" if actions else ""
            target = HERE / f"{out}.svg"
            subprocess.run(["inkscape", str(source),
                            f"--actions={steps}export-type:svg;export-filename:{target};"
                            "export-do"], check=True, capture_output=True)
            print(target, target.stat().st_size, "bytes")


if __name__ == "__main__":
    main()
