# Draws the paper's figures 5 and 7-12 from a study's results.json, and
# figures 4 and 6 from the tiles that `vkiso study` rendered (DIR/renders/).
#
#   python3 plots.py DIR       reads DIR/results.json, writes DIR/fig*.png
#
# `vkiso study` embeds this file and writes a copy into its output directory,
# so the figures can be redrawn from the numbers without rerunning the study.
# Each figure is drawn as small multiples, one panel per object with its own
# scale, because the objects' errors differ by orders of magnitude (the noised
# sphere's area error dwarfs every other). Figures 4 and 6 are grids of the
# rendered tiles, each at its own pixel size, with the objects named on the
# rows and the methods on the columns (results.json's "renders").
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The paper's four, then mc33 (Marching Cubes 33, beside them).
METHODS = ["mc", "mt5", "mt6", "ccl", "mc33"]
COLOURS = {"mc": "#4c72b0", "mt5": "#55a868", "mt6": "#c44e52", "ccl": "#8172b2", "mc33": "#dd8452"}
# The methods that cut cells, not tetrahedra: their volume is the one the mesh bounds.
CUBE_METHODS = ("mc", "mc33")


def load(directory):
    with open(os.path.join(directory, "results.json")) as f:
        return json.load(f)


def by_object(rows):
    objects = []
    for r in rows:
        if r["spec"] not in objects:
            objects.append(r["spec"])
    table = {(r["spec"], r["method"]): r for r in rows}
    return objects, table


def small_multiples(results, title, ylabel, value, methods=METHODS, note=None):
    """One bar panel per object; value(row) gives the bar height or None."""
    objects, table = by_object(results["objects"])
    fig, axes = plt.subplots(1, len(objects), figsize=(2.6 * len(objects) + 1, 3.6), squeeze=False)
    for ax, obj in zip(axes[0], objects):
        heights, labels, colours = [], [], []
        for m in methods:
            row = table.get((obj, m))
            v = value(row) if row is not None else None
            if v is None:
                continue
            heights.append(v)
            labels.append(m)
            colours.append(COLOURS[m])
        bars = ax.bar(labels, heights, color=colours)
        for b, h in zip(bars, heights):
            ax.annotate("%.3g" % h, (b.get_x() + b.get_width() / 2, h), ha="center",
                        va="bottom" if h >= 0 else "top", fontsize=7)
        ax.axhline(0, color="black", linewidth=0.6)
        ax.set_title(obj, fontsize=9)
        ax.tick_params(labelsize=8)
        ax.margins(y=0.18)
    axes[0][0].set_ylabel(ylabel)
    fig.suptitle(title + ("\n" + note if note else ""), fontsize=10)
    fig.tight_layout()
    return fig


def save(fig, directory, name):
    fig.savefig(os.path.join(directory, name), dpi=110)
    plt.close(fig)


def object_label(spec):
    """An object spec as a row's name: the object, its parameters below."""
    name, _, params = spec.partition(":")
    return name, params.replace(",", ", ")


def tile_grid(directory, title, row_specs, columns, tiles, tile_size, name):
    """The tiles (rows of files under directory) at their own size, one pixel
    for one, with the row's object to the left and the column's method above."""
    missing = [f for row in tiles for f in row if not os.path.exists(os.path.join(directory, f))]
    if missing:
        print("plots.py: %s not drawn: %d tiles missing (%s ...)" % (name, len(missing), missing[0]), file=sys.stderr)
        return
    tw, th = tile_size
    nrows, ncols = len(tiles), len(columns)
    labels = [object_label(s) for s in row_specs]
    dpi, gap, top, right, bottom = 100, 6, 62, 10, 10
    left = 24 + 8 * max(max(len(a), len(b)) for a, b in labels)  # about 8 px a character at 11 pt
    width = left + ncols * tw + (ncols - 1) * gap + right
    height = top + nrows * th + (nrows - 1) * gap + bottom
    fig = plt.figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    for r, row in enumerate(tiles):
        if len(row) != ncols:
            raise SystemExit("plots.py: %s: row %d has %d tiles for %d columns" % (name, r, len(row), ncols))
        for c, f in enumerate(row):
            image = plt.imread(os.path.join(directory, f))
            if image.shape[1] != tw or image.shape[0] != th:
                raise SystemExit("plots.py: %s is %dx%d, not %dx%d" % (f, image.shape[1], image.shape[0], tw, th))
            x, y = left + c * (tw + gap), top + r * (th + gap)
            ax = fig.add_axes([x / width, 1.0 - (y + th) / height, tw / width, th / height])
            ax.imshow(image, interpolation="none")
            ax.set_xticks([])
            ax.set_yticks([])
            for spine in ax.spines.values():  # a thin frame: where one tile ends
                spine.set_edgecolor("#c8c8c8")
                spine.set_linewidth(0.8)
            if r == 0:
                ax.set_title(columns[c], fontsize=13, fontweight="bold", pad=5)
            if c == 0:
                obj, params = labels[r]
                ax.text(-12.0 / tw, 0.5, obj + ("\n" + params if params else ""), transform=ax.transAxes,
                        ha="right", va="center", fontsize=11, linespacing=1.4)
    fig.text(0.5, 1.0 - 8.0 / height, title, ha="center", va="top", fontsize=11)
    fig.savefig(os.path.join(directory, name), dpi=dpi)
    plt.close(fig)


def draw_renders(directory, results):
    renders = results.get("renders")
    if renders is None or "skipped" in renders:
        return  # no Vulkan device drew them (results.json says why), or an older results.json
    grid = renders.get("grid", results["grid"])
    f4 = renders["fig04"]
    tile_grid(directory, "Fig. 4 - each object (rows) extracted by each method (columns), grid %d^3" % grid,
              f4["rows"], f4["columns"], f4["tiles"], f4["tile_size"], f4["file"])
    f6 = renders["fig06"]
    tile_grid(directory, "Fig. 6 - the cube's corner, grid %d^3, about %g cells across, with each method's triangles"
              % (grid, f6["cells_across"]), [f6["object"]], f6["columns"], [f6["tiles"]], f6["tile_size"], f6["file"])


def main(directory):
    results = load(directory)
    grid = results["grid"]
    draw_renders(directory, results)

    save(small_multiples(results, "Fig. 5 - triangles position difference P_ERR (grid %d^3)" % grid,
                         "P_ERR (cells)", lambda r: r["p_err"]),
         directory, "fig05_position_error.png")

    save(small_multiples(results, "Fig. 7 - RMS distance to MC's mesh (samples of the method's mesh to MC)",
                         "RMS (cells)", lambda r: r["vs_mc"]["forward"]["rms"] if r["vs_mc"] else None,
                         methods=METHODS[1:], note="RMS = sqrt(sum x^2 / n), Metro's sampling"),
         directory, "fig07_rms.png")

    save(small_multiples(results, "Fig. 8 - symmetrical Hausdorff distance to MC's mesh",
                         "Hausdorff (cells)", lambda r: r["vs_mc"]["hausdorff"] if r["vs_mc"] else None,
                         methods=METHODS[1:]),
         directory, "fig08_hausdorff.png")

    save(small_multiples(results, "Fig. 9 - area relative to the mathematical area",
                         "(A - A_ref) / A_ref  [%]", lambda r: 100.0 * r["area_error"]),
         directory, "fig09_area.png")

    def paper_volume(r):
        # The paper's tetrahedral volume where it exists; MC's is the volume its mesh bounds.
        e = r["volume_tetrahedral_error"]
        return 100.0 * (e if e is not None else r["volume_error"])

    save(small_multiples(results, "Fig. 10 - volume relative to the mathematical volume",
                         "(V - V_ref) / V_ref  [%]", paper_volume,
                         note="mt5, mt6, ccl: the paper's tetrahedral volume; mc: the volume its mesh bounds"),
         directory, "fig10_volume.png")

    # Fig. 11, left: the error itself; right: the error times r^2, which takes
    # out the 1/r^2 decay of the interpolation error and leaves the
    # oscillation as the sphere's surface slides through the lattice.
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    sweep = results["sphere_sweep"]
    styles = {"mc": "-", "mt5": "-", "mt6": "--", "ccl": "-", "mc33": ":"}
    for m in METHODS:
        rows = [r for r in sweep if r["method"] == m]
        key = "error_tetrahedral" if m not in CUBE_METHODS else "error"
        rs = [r["r"] for r in rows]
        ax.plot(rs, [100.0 * r[key] for r in rows], styles[m], marker=".", markersize=3,
                linewidth=1, label=m, color=COLOURS[m])
        ax2.plot(rs, [r[key] * r["r"] ** 2 for r in rows], styles[m], marker=".", markersize=3,
                 linewidth=1, label=m, color=COLOURS[m])
    ax.axhline(0, color="black", linewidth=0.6)  # the right panel keeps its own range: the wiggles are small
    for a in (ax, ax2):
        a.set_xlabel("sphere radius r (cells)")
        a.grid(alpha=0.3)
        a.legend()
    ax.set_ylabel("(V_TR - V) / V  [%]")
    ax2.set_ylabel("r^2 (V_TR - V) / V  [cells^2]")
    ax.set_title("Fig. 11 - sphere volume error")
    ax2.set_title("the same times r^2: the oscillation")
    readable = [r for r in sweep if r["r"] >= 6] or sweep  # a sweep below r = 6: all of it
    lo = min(100.0 * r.get("error_tetrahedral", r["error"]) for r in readable)
    hi = max(100.0 * r.get("error_tetrahedral", r["error"]) for r in readable)
    pad = 0.15 * (hi - lo if hi > lo else 1.0)
    ax.set_ylim(min(lo, 0) - pad, max(hi, 0) + pad)  # small radii err by far more; keep r >= 6 readable
    fig.tight_layout()
    save(fig, directory, "fig11_sphere_volume_error.png")

    objects, table = by_object(results["objects"])
    fig, ax = plt.subplots(figsize=(1.6 * len(objects) + 2, 4))
    width = 0.8 / len(METHODS)  # a group per object, centred on its tick, with a gap to the next
    for i, m in enumerate(METHODS):
        xs = [k + (i - 0.5 * (len(METHODS) - 1)) * width for k in range(len(objects))]
        all_tris = [table[(o, m)]["triangles"] for o in objects]
        clean = [table[(o, m)]["triangles_nondegenerate"] for o in objects]
        ax.bar(xs, all_tris, width, color=COLOURS[m], alpha=0.45)
        ax.bar(xs, clean, width, color=COLOURS[m], label=m)
    ax.set_xticks(range(len(objects)))
    ax.set_xticklabels(objects)
    ax.set_ylabel("triangles")
    ax.set_title("Fig. 12 - number of extracted triangles (pale: with the zero-area ones)")
    ax.legend()
    fig.tight_layout()
    save(fig, directory, "fig12_triangles.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plots.py DIR (the directory holding results.json)")
    main(sys.argv[1])
