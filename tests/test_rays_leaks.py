"""No leaks: every full line through a closed solid crosses its boundary an even number
of times. Lines are walked through all their hits (`ray_checks.walk_lines`: each next
query starts at the last hit, and hits within 1e-7 of the model size of each other are
one crossing, far above the 1e-9 error of a hit's t and far below the gap between two
real crossings; where they cross in both senses, at a vertex or an edge, OCC's
classifier on either side tells one crossing from two; see RELATIVE_WALK_STEP).

- the four analytic solids, made with CadQuery here: 10^6 random lines each (two random
  points of the bounding box grown by 10%), plus lines through points exactly on their
  B-rep edges, at their vertices and on the boundaries of their patches (where patches
  of one face meet), in random directions that cross the boundary there (OCC classifies
  the two sides of the point; lines that only touch an edge are not crossings);
- the closed solids of samples/*.step and of the shared STEP data (closed by OCC's
  BRepCheck_Analyzer and its shells' closed flags, body by body), with fewer lines
  (`illustrate bench ray-checks` runs 10^6 a body).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import SHARED_DATA

cq = pytest.importorskip("cadquery")
rc = pytest.importorskip("illustrator.bench.ray_checks")

SAMPLES = Path(__file__).resolve().parents[1] / "samples"

ANALYTIC_LINES = 1_000_000
BOUNDARY_LINES = 2_000  # per kind (edge, vertex, seam) and analytic solid
SAMPLE_LINES = 50_000  # per sample file, shared among its closed bodies
SAMPLE_BOUNDARY_LINES = 300
DATA_LINES = 1_500  # per shared file, shared among its closed bodies
DATA_BOUNDARY_LINES = 15  # per kind, per file (OCC's solid classifier is slow on big parts)

SOLIDS = {
    "sphere": lambda: cq.Workplane().sphere(10).val(),
    "torus": lambda: cq.Solid.makeTorus(10, 3),
    "cylinder": lambda: cq.Workplane().cylinder(20, 5).val(),  # with its two caps
    "filleted_box": lambda: cq.Workplane().box(20, 14, 10).edges().fillet(2).val(),
}

_models = {}


def model_of(name):
    if name not in _models:
        _models[name] = rc.occ_model(SOLIDS[name]())
    return _models[name]


def boundary_line_set(model, body, n, rng, kind):
    shape = model.bodies[body]
    if kind == "seam":
        points = rc.patch_seam_points(rc.body_scene(model.scene, body), n, rng)
    else:
        points = rc.boundary_points(shape, n, rng, kind)
    o, d, failed = rc.crossing_lines(shape, points, model.size, rng)
    return o, d, failed


def describe(report, origins, directions, k=3):
    return "; ".join(f"origin {origins[i].tolist()} direction {directions[i].tolist()} "
                     f"crossings {report.crossings[i]}" for i in report.violations[:k])


@pytest.mark.parametrize("name", list(SOLIDS))
def test_analytic_solid_is_closed(name):
    model = model_of(name)
    assert rc.closed_bodies(model) == [0] and len(model.bodies) == 1


@pytest.mark.parametrize("name", list(SOLIDS))
def test_random_lines_do_not_leak(name):
    model = model_of(name)
    scene, sides = model.scene, rc.SolidSides(model.bodies[0], model.size)
    rng = np.random.default_rng(sum(map(ord, name)))
    violations, crossed = 0, 0
    for _ in range(ANALYTIC_LINES // 250_000):
        o, d = rc.random_lines(scene, 250_000, rng)
        report = rc.leak_check(scene, (o, d), sides=sides)
        violations += report.count
        crossed += int(np.count_nonzero(report.crossings))
        assert report.count == 0, f"{name}: {describe(report, o, d)}"
    assert crossed > 0.2 * ANALYTIC_LINES  # the lines do meet the solid


@pytest.mark.parametrize("kind", rc.BOUNDARY_KINDS)
@pytest.mark.parametrize("name", list(SOLIDS))
def test_lines_through_edges_vertices_and_seams_do_not_leak(name, kind):
    model = model_of(name)
    rng = np.random.default_rng(sum(map(ord, name + kind)))
    o, d, failed = boundary_line_set(model, 0, BOUNDARY_LINES, rng, kind)
    assert len(o) >= 0.5 * BOUNDARY_LINES, f"only {len(o)} crossing lines found"
    report = rc.leak_check(model.scene, (o, d), sides=rc.SolidSides(model.bodies[0], model.size))
    assert report.count == 0, f"{name} {kind}: {report.count} of {len(o)}: {describe(report, o, d)}"


MAX_BODIES = 4  # per file in the suite (the first ones in Scene order)


def closed_solid_checks(model, lines, boundary, rng):
    """The suite's share of the checks: the first MAX_BODIES watertight bodies
    (rc.watertight_bodies), the line counts shared among them."""
    bodies = rc.watertight_bodies(model, rc.WATERTIGHT_LINES, rng)[:MAX_BODIES]
    if not bodies:
        return [], []
    return bodies, rc.closed_solid_checks(model, bodies, max(lines // len(bodies), 100),
                                          max(boundary // len(bodies), 5), rng)


def kernel_leaks(model, results):
    """rc.kernel_leaks, told as one line per leaking line set."""
    sorted_leaks = rc.kernel_leaks(model, results)
    ours_only = sorted_leaks.ours_only
    bad = []
    for r, ours in ours_only:
        shown = "; ".join(f"origin {r.origins[i].tolist()} direction {r.directions[i].tolist()} "
                          f"crossings {r.report.crossings[i]}" for i in ours[:2])
        bad.append(f"body {r.body} {r.kind}: {len(ours)} of {r.report.lines}: {shown}")
    return bad, sorted_leaks.data_gaps + sorted_leaks.data_overlaps + sorted_leaks.occ_misses


SAMPLE_FILES = sorted(p.name for p in SAMPLES.glob("*.step"))


@pytest.mark.parametrize("name", SAMPLE_FILES)
def test_sample_solids_do_not_leak(name):
    model = rc.occ_model(SAMPLES / name)
    bodies, results = closed_solid_checks(model, SAMPLE_LINES, SAMPLE_BOUNDARY_LINES,
                                          np.random.default_rng(sum(map(ord, name))))
    assert bodies, f"{name}: no closed solid"
    bad = [f"body {r.body} {r.kind}: {r.report.count} of {r.report.lines}: "
           f"{describe(r.report, r.origins, r.directions, 2)}" for r in results if r.report.count]
    assert not bad, f"{name}: " + " | ".join(bad)


DATA_FILES = sorted(p.name for p in (SHARED_DATA / "step").glob("*.st*p")) if SHARED_DATA.is_dir() else []

# Confirmed kernel leaks on the shared data (file -> reason); see the report.
DATA_KNOWN: dict[str, str] = {
    # None now: the lines of the two that were (as1-oc-214 body 0, Gemini body 5) cross
    # 2 and 6 times since rim hits pair up (ray_scene.hpp, intersect).
}


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("name", DATA_FILES or [pytest.param(None, marks=pytest.mark.skip(
    reason="../shared/data not present"))])
def test_shared_data_solids_do_not_leak(name, shared_data):
    model = rc.occ_model(shared_data / "step" / name)
    bodies, results = closed_solid_checks(model, DATA_LINES, DATA_BOUNDARY_LINES,
                                          np.random.default_rng(sum(map(ord, name))))
    if not bodies:
        pytest.skip(f"{name}: no closed, watertight solid by OCC's checks")
    bad, gaps = kernel_leaks(model, results)
    print(f"{name}: {len(bodies)} closed bodies, {sum(r.report.lines for r in results)} lines, "
          f"{gaps} odd or out of order by OCC too (data gaps and overlaps), {len(bad)} leaking line sets")
    if name in DATA_KNOWN and bad:
        # Not strict: these leaks are rare and depend on the draw; the reproductions
        # below (test_known_data_leak) are strict.
        pytest.xfail(DATA_KNOWN[name])
    assert not bad, f"{name}: " + " | ".join(bad)


# Lines that leaked once (file, body, origin, direction): our crossing count must equal
# OCC's. Faces that meet only within their tolerance left a gap between their patches
# (Dragon: planes 135 and 105, 3e-10 apart, the line missed both), or a ray met one face
# inside its tolerance band and its neighbour exactly, 3e-5 to 1e-2 apart along the
# ray: two crossings for one (as1-oc-214: B-spline 3 and plane 0, tolerances 2.6e-5;
# dm1-oc-214 likewise, both hits only within tolerance; Daylight: B-spline 18 and plane
# 115, tolerances 2.9e-3 and 2.4e-3); and two real crossings (in, then out) closer than
# their faces' tolerances must stay two. The tolerant hit may also come after its
# neighbour's exact one (Drop_Effect: B-spline 166 entered exactly, cylinder 156 1.6e-5
# later within its 2.4e-3 tolerance; planes 111 and 76 left at their shared edge,
# cylinder 71 9.4e-4 later within its 9.5e-3): the crossing was counted already.
# A tolerant hit with no neighbour near counts only where its sense fits the hits
# before and after it (11752: B-spline 492 met 4.8e-3 outside its edge with cylinder
# 393, tolerances 5.5e-3, a second entry in a row; boxed_sphere: B-spline 131 left
# within its 5.9e-2, and again through cylinder 156), and a point near a trim loop is
# near by its distance to the curve, not along an axis (dm1-oc-214 body 2: plane 0 met
# 2.5e-5 from its hole's edge, tolerance 2.8e-5, 3.5e-5 away along both axes). A root
# past a patch's side by rounding alone is the extension strip's to keep (DB15: a line
# through an edge met plane 90 6.5e-13 past its patch, whose box culled it). Two faces
# met on their rims (within their tolerance of their loops) at a shared edge are one
# crossing (as1-oc-214: 8e-6 apart, tolerances 2.6e-5); the hit before a lone tolerant
# one may be on its own patch (ftc_07: cylinder 249 left, then met again 9 later within
# its tolerance outside its edge); a closed-form face extends past a pole (ftc_10: a
# line through a cone's apex met it 5e-12 past its collapsed side, and a closed-form
# sub-patch's box holds its face's tolerance: another apex root was 2.5e-11 past the box
# of its sub-patch); a rim hit pairs only with a hit within both tolerances of it (ftc_11:
# plane 0 left 0.15 along a grazing ray after cylinder 35, tolerance 0.014).
DATA_REGRESSIONS = {
    "edge of planes 135 and 105 missed": (
        "voron0_Hotend_Mount_Dragon.step", 0,
        [7.055380636627453, 130.59900091771516, 59.69954444653405],
        [0.09813614678914988, -0.3635337842100502, -0.9263975844265242]),
    "extra hit on B-spline face 18": (
        "voronhw_Daylight_Brackets_2020.step", 0,
        [-89.42756559822347, 11.319302785637966, 18.139075080947514],
        [-0.5457530885185018, -0.412104875343403, -0.7296047821188637]),
    "extra hit on the extension of B-spline face 3": (
        "as1-oc-214.stp", 3,
        [101.4549767092751, 561.1733055118721, 218.13785677180968],
        [-0.13582841570063306, -0.9242997011168419, -0.3566801143932369]),
    "extension of B-spline face 6 and plane 0, both only within tolerance": (
        "dm1-oc-214.stp", 1,
        [-125.30123050833772, -108.87323518828981, -258.59126232375957],
        [0.5264287466229349, 0.20353123149112864, 0.8254985236429623]),
    "tolerant hit of cylinder 156 after B-spline 166's exact one": (
        "voron0_FS_Hotend_Mount_Drop_Effect_XG.step", 0,
        [-48.15550471595866, 42.23287601268318, 172.159639922567],
        [0.2698225010860844, -0.20388598224819507, -0.9410772147652597]),
    "tolerant hit of cylinder 71 after the shared edge of planes 111 and 76": (
        "voron0_FS_Hotend_Mount_Drop_Effect_XG.step", 0,
        [-82.78192156265865, 73.14742004789483, 79.8372234038675],
        [0.6894165614325318, -0.5462230253023176, -0.4757575132902558]),
    "two crossings 7e-3 apart, within the faces' 9e-3 tolerance (in, then out)": (
        "voronhw_Daylight_Brackets_2020.step", 0,
        [-96.41054445245258, -7.197376586882272, -15.44538939942294],
        [-0.30026300578194465, 0.4413346440156375, 0.8456156688179225]),
    "a tolerant entry of B-spline 492 after plane 390's": (
        "11752.stp", 0,
        [3200.364423807506, -504.4751833238921, 554.9542067415057],
        [-0.9776000572542182, 0.14627747090757165, -0.1513308612327097]),
    "a tolerant exit of B-spline 131 before cylinder 156's": (
        "boxed_sphere.step", 0,
        [-8.947269941038932, 23.77479074598819, 33.237523488126385],
        [0.1182256840244723, -0.5990274564589413, -0.7919525200700334]),
    "plane 0 met 2.5e-5 from its hole's edge, at 45 degrees to the parameter axes": (
        "dm1-oc-214.stp", 2,
        [11.056291935060276, -150.47471926567732, -43.09076172662627],
        [0.27131060329160755, 0.8132680844118212, 0.5147675003520238]),
    "a tolerant entry of cylinder 249 after its own exit": (
        "nist_ftc_07_asme1_ap242-e2.stp", 0,
        [178.53460341805817, 296.71241319033413, -776.5761472662152],
        [-0.35602699734084037, -0.3939718008254093, 0.8473670971419939]),
    "a line through a cone's apex, 5e-12 past its patches": (
        "nist_ftc_10_asme1_ap242-e2.stp", 0,
        [-116.8204638902279, -280.17013351039895, -138.95793228268855],
        [0.47772502106076026, 0.823903776960143, 0.30489567160474285]),
    "a seam line through a cone's apex, 2.5e-11 past its sub-patches' boxes": (
        "nist_ftc_10_asme1_ap242-e2.stp", 0,
        [-227.0423099454313, -60.979076835883504, 255.1603666718871],
        [0.7286460467839918, 0.22100620092653736, -0.6482524181660101]),
    "a rim exit of plane 0 after cylinder 35's, 0.15 apart": (
        "nist_ftc_11_asme1_ap242-e2.stp", 0,
        [-16.09638675093648, -129.14405622589518, -122.10885355303802],
        [-0.05013543498255909, 0.7252541735924316, 0.6866533491113755]),
    "B-spline 51 left past its edge, then entered": (
        "boxed_sphere.step", 0,
        [-4.654208452126148, 39.80176245875739, -3.8312850513874115],
        [0.1889003312039818, -0.9819759530445147, 0.006316052037706544]),
    "a line through the edge of plane 90 and cylinder 91, both missed": (
        "kicad_DB15_HD_Norcomp_180-M15-213R911.step", 0,
        [-28.311451576984172, 51.69145517478394, 37.45868367651329],
        [0.4946524906792229, -0.7509023682265353, -0.43756661990675455]),
    "cylinder 10 entered after B-spline 23 left, both within the cone's tolerance": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 2,
        [83.29239704889851, 2.1149623689329804, -26.294871313906114],
        [0.33901065009492654, 0.4670615832461897, 0.8166549189087015]),
    "a hit 1.3e-3 inside plane 40, by a hole's trims 1.6e-3 apart": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 5,
        [87.49458233068124, 8.166291885234527, -26.464938415218487],
        [-0.5053907489360986, 0.14460726700979099, 0.85068732752861]),
    "cylinder 20 entered after a stray entry at cylinder 0 that did not count": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 2,
        [104.70186419166542, 30.213445628502104, 19.54738174969001],
        [-0.4387439535613825, -0.6226442182047401, -0.6479335774209695]),
    "cylinder 19 entered after a stray entry at cylinder 1 that did not count": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 3,
        [97.62129800541533, 69.95879188958904, 10.917059894942659],
        [-0.23127158402050818, -0.8958921738953304, -0.3793292332232571]),
    "cone 22 no partner of B-spline 36's exit, cylinder 10 entered between them": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 5,
        [91.75377822315542, 22.67320010012974, 11.624422596441846],
        [-0.6831198752128615, -0.3192376544913356, -0.6568367803678743]),
    "plane 39 and B-spline 41 left 0.071 apart, each past its edge": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 3,
        [83.94128109135922, 55.12129565147532, 26.729478788316193],
        [0.30164267704971903, -0.3664865924441481, -0.8801700250184368]),
    "cylinder 56 entered and left 0.012 apart, tolerance 0.055": (
        "boxed_sphere.step", 0,
        [1.5470869546704615, 36.17705341357395, -6.966461169921734],
        [0.1075310892135992, -0.9794734798546535, 0.17049565130510674]),
    "B-spline 99 met in and out 0.035 apart past its edge, after cylinder 93's entry": (
        "boxed_sphere.step", 0,
        [37.94227195516076, 8.190418297127732, 3.0143853565810756],
        [-0.9641491662727184, -0.2651321680573545, 0.011014473969679889]),
    "out through a vertex of three planes, where cylinder 6's hit enters": (
        "voronhw_Hall_Effect_XY_Endstop.step", 3,
        [-40.18590652858819, -85.2681337443651, 82.67651897502743],
        [0.34304721784898173, 0.6628639569140808, -0.6655298497815714]),
}

# Lines where OCC's count is not the crossings' (file, body, origin, direction, our
# count, why): its senses do not alternate.
DATA_OCC_MISCOUNTS = {
    "OCC meets planes 33 and 32 outside their edge": (
        "kicad_Hammond_1551USB1_35x20.stp", 3,
        [-38.81823769783023, -15.314329542782385, 24.871995148514923],
        [0.7534146667870957, 0.24881488660694284, -0.6086521930239499],
        2, "OCC: in at plane 36, in at 33 and out at 32 (both ON their boundaries, 3.7e-3 "
           "apart, tolerance 3.2e-3), out at cone 46: the pair is the line passing outside "
           "the edge of 33 and 32; in at 36 and out at 46 are the crossings"),
    "OCC meets plane 0 and B-spline 6 at their edge as two crossings": (
        "as1-oc-214.stp", 0,
        [221.63294793753204, 329.3839083278765, -398.63259116300213],
        [-0.082721282833307, -0.49141393835258057, 0.8669887718760942],
        2, "in at plane 0 and in at B-spline 6, 8e-6 apart (tolerances 2.6e-5, the walk's "
           "step 5e-6): one entry where the two faces overlap at their shared edge, and the "
           "exit through plane 1"),
    "OCC's t at cylinder 10 through a vertex 3e-7 off": (
        "voronhw_Hall_Effect_XY_Endstop.step", 4,
        [-1.8062507908995014, 51.04404019687777, 109.88424892048253],
        [0.00014999034692700358, -0.45821125605505425, -0.8888433058348053],
        4, "in at plane 0; at the vertex out through plane 9 and in through plane 17 and "
           "cylinder 10; out at cylinder 10 1.5e-5 later. OCC places cylinder 10's hit at "
           "the vertex 3.1e-7 past the planes', beyond the walk's step 2.7e-7: a second entry"),
    "OCC's intersector misses B-spline 41 where its trims reach 0.007 past cylinder 0": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 3,
        [88.49027169373333, 55.06810260892136, 27.55122255060777],
        [0.09308678572874429, -0.35363615432433904, -0.9307396632127498],
        11, "out at plane 39, then out at B-spline 41 0.79 later, inside its trims (GeomAPI_IntCS "
            "and FClass2d: IN) where they reach 0.007 past cylinder 0's edge (tolerances 0.0076), "
            "which IntCurvesFace_ShapeIntersector does not meet: the line passes through the "
            "overhang and not the cylinder, and its count is odd"),
    "OCC's intersector misses B-spline 54": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 5,
        [50.773146121057394, 29.051294139951306, -16.944826074205125],
        [0.7107011821305702, -0.5517221775095843, 0.436470466998963],
        3, "in and out at cylinder 14, out at B-spline 54 1.7 mm inside its trims (GeomAPI_IntCS "
           "and FClass2d: IN), which IntCurvesFace_ShapeIntersector does not meet: the body is "
           "open along this line, and its count odd"),
}


# Leaks that `illustrate bench ray-checks` found at its full counts (10^6 lines a body)
# and that are not fixed: strict, so that a fix shows. (file, body, origin, direction,
# why.)
DATA_LEAKS_OPEN = {
    "the entry at cylinder 19, 0.0107 past its trims, missed": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 2,
        [92.67193770610614, 19.071480833576036, -28.792816337607697],
        [-0.03278529430245308, -0.20013206940081188, 0.9792202404336064],
        "the line meets cylinder 19's surface 0.0107 from the image of its trims and 0.0067 from "
        "the 3D edge (tolerances: face 0.0072, edge 0.004; OCC: ON); our tolerant band reaches "
        "the face tolerance from the trims, not from the 3D edge, and no other face is near"),
    "Gemini body 3, a random line": (
        "voron0_Fly_Gemini_V2_Din_Mount_2pc.step", 3,
        [91.71708449679808, 59.98942981247698, 17.980860005967156],
        [0.018427587133848896, -0.5727396191970746, -0.8195302023930628],
        "found at dc92f0a, not yet looked into"),
    "a line touching a vertex from outside, one hit reported there": (
        "voronhw_Hall_Effect_XY_Endstop.step", 10,
        [-46.93558428343922, 25.715733838903596, 98.05334914900496],
        [0.455906562084638, -0.2509781875417429, -0.8539081660380277],
        "out at plane 4, then at one point plane 100 (tolerant, out), cylinder 76 (out, on its "
        "edge) and plane 75 (tolerant, in): OCC's sides say the line touches the solid there "
        "(two crossings or none), and we report cylinder 76 alone, an exit with no entry"),
    "Hall_Effect body 12, an edge line": (
        "voronhw_Hall_Effect_XY_Endstop.step", 12,
        [-41.22413669116304, 16.836518214406325, 106.85365906742551],
        [0.364607485618203, -0.10055783835060007, -0.9257156704828036],
        "found at dc92f0a (where OCC's count, its clusters now told by its classifier, first "
        "judges such lines), not yet looked into"),
}


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("case", list(DATA_REGRESSIONS) + [
    pytest.param(k, marks=pytest.mark.xfail(strict=True, reason=v[4])) for k, v in DATA_LEAKS_OPEN.items()])
def test_data_leak_regression(case, shared_data):
    """Our crossing count equals OCC's on lines that once leaked, and (known failures) on
    those that leak now."""
    name, body, o, d = (DATA_REGRESSIONS[case] if case in DATA_REGRESSIONS else DATA_LEAKS_OPEN[case][:4])
    model = rc.occ_model(shared_data / "step" / name)
    scene = rc.body_scene(model.scene, body)
    o, d = np.array([o]), np.array([d])
    report = rc.leak_check(scene, (o, d), sides=rc.SolidSides(model.bodies[body], model.size))
    ours = report.crossings[0]
    occ = rc.occ_line_crossings(model.bodies[body], o, d, model.size, report.step)[0]
    assert ours == occ, f"{case}: {ours} crossings, OCC {occ}"


@pytest.mark.requires_shared_data
@pytest.mark.parametrize("case", list(DATA_OCC_MISCOUNTS))
def test_data_occ_miscount(case, shared_data):
    """Where OCC's count is wrong, ours is the crossings' (and OCC's still differs: the
    case stays an example of it)."""
    name, body, o, d, expected, why = DATA_OCC_MISCOUNTS[case]
    model = rc.occ_model(shared_data / "step" / name)
    o, d = np.array([o]), np.array([d])
    report = rc.leak_check(rc.body_scene(model.scene, body), (o, d),
                           sides=rc.SolidSides(model.bodies[body], model.size))
    ours = report.crossings[0]
    occ = rc.occ_line_crossings(model.bodies[body], o, d, model.size, report.step)[0]
    assert ours == expected, f"{case}: {ours} crossings, expected {expected} ({why})"
    assert occ != expected, f"{case}: OCC counts {occ} now"
