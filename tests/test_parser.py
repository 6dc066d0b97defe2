"""The script language: the chapter's lines parse unchanged, and every error says where and why."""
import pytest
from hypothesis import given, settings, strategies as st

import mocaptutor as mt

# every command line printed in section 13.5, verbatim (punctuation and all)
CHAPTER = """\
position root RHIP LHIP .5
orient root RHIP x+ LBAK z+,
rotate root x+ 45.
position rhips root RHIP 0
move rhips 6 0 0
position rknee RKNE RANK 0
orient rknee RANK Y- RHIP Z+
move rknee -2 0 0
position rankle RANK RKNE 0
orient rankle RKNE Y+ RHIP Z+
move rankle -2 0 0.
orient rhips rknee Y- rankle Z+
position rknee rhips rknee 0
move rknee 0 -15 0,
orient rknee rankle Y- rhips Z-
position rankle rknee rankle 0
move rankle 0 -14 0.
"""


def test_every_chapter_line_parses():
    s = mt.parse_script(CHAPTER)
    assert len(s.commands) == 17
    kinds = [c.kind for c in s.commands]
    assert kinds[:3] == ["position", "orient", "rotate"]
    o = s.commands[1]
    assert (o.target, o.m2, str(o.a1), o.m3, str(o.a2)) == ("root", "RHIP", "x+", "LBAK", "z+")
    assert s.commands[2].degrees.evaluate({}) == 45.0
    assert [float(e.evaluate({})) for e in s.commands[13].offset] == [0.0, -15.0, 0.0]


def test_book_punctuation_is_a_warning():
    s = mt.parse_script(CHAPTER)
    lines = sorted({w.line for w in s.warnings})
    assert lines == [2, 3, 11, 14, 17]
    assert all("book punctuation" in w.message for w in s.warnings)


def test_both_orient_orders_mean_the_same():
    a = mt.parse_script("position k A B 0\norient k RANK Y- RHIP Z+").commands[1]
    b = mt.parse_script("position k A B 0\norient k Y- RANK Z+ RHIP").commands[1]
    assert (a.m2, a.a1, a.m3, a.a2) == (b.m2, b.a1, b.m3, b.a2)
    assert a.form == "chapter-example" and b.form == "chapter-syntax"


def test_axes_are_case_insensitive():
    s = mt.parse_script("position k A B 0\norient k A y- B z+\norient k A Y- B Z+")
    assert s.commands[1].a1 == s.commands[2].a1 and s.commands[1].a2 == s.commands[2].a2


def test_declarations():
    s = mt.parse_script("""
        units in        # inches, as in the chapter
        param thigh 15
        param knee_offset 2
        param twice (2*knee_offset)
        singular hold tol=0.01
        pass 1
        position root RHIP LHIP .5
        move root -knee_offset 2*knee_offset (thigh / 3)
        pass 2
        rotate root x+ degrees(radians(45))
        joint root
        joint child root zxy
        joint other root
        angles kneeA root child YXZ sign=+-+ order=132 offset=-90,0,0
    """)
    assert s.units == "in"
    assert s.params == {"thigh": 15.0, "knee_offset": 2.0, "twice": 4.0}
    assert s.singular == "hold" and s.tol == 0.01
    assert s.passes == ["1", "2"]
    assert [c.pass_name for c in s.commands] == ["1", "1", "2"]
    assert [e.evaluate(s.params) for e in s.commands[1].offset] == [-2.0, 4.0, 5.0]
    assert [(j.name, j.parent, j.sequence) for j in s.joints] == [
        ("root", None, "ZXY"), ("child", "root", "zxy"), ("other", "root", "ZXY")]
    a = s.angle_outputs[0]
    assert (a.sign, a.order, [e.evaluate({}) for e in a.offset]) == ((1, -1, 1), (0, 2, 1), [-90, 0, 0])


def test_overrides_flow_through_dependent_params():
    s = mt.parse_script("param a 2\nparam b (3*a)\nparam c 1")
    assert s.resolve_params({"a": 10}) == {"a": 10.0, "b": 30.0, "c": 1.0}
    assert s.resolve_params(subject={"c": 7, "zz": 1}) == {"a": 2.0, "b": 6.0, "c": 7.0}
    with pytest.raises(mt.ScriptError, match="did you mean a"):
        s.resolve_params({"aa": 1})


def test_orient_options():
    s = mt.parse_script("position k A B 0\norient k A y- B z+ fallback=C tol=0.05\n"
                        "orient k A y- B z+ policy=hold")
    o1, o2 = s.commands[1], s.commands[2]
    assert (o1.policy, o1.fallback, o1.tol.evaluate({})) == ("fallback", "C", 0.05)
    assert o2.policy == "hold"


@pytest.mark.parametrize("text,line,col,words", [
    ("positon root A B .5", 1, 1, "did you mean position"),
    ("position root A B", 1, 17, "position takes 4 arguments, got 3"),
    ("position root A B .5 7", 1, 22, "takes 4 arguments, got 5"),
    ("position root A B .5\nmove root 1 2", 2, 13, "move takes 4 arguments"),
    ("position root A B .5\nrotate root w+ 45", 2, 13, "not an axis"),
    ("position root A B .5\norient root A x+ B x-", 2, 20, "letter x twice"),
    ("position root A B .5\norient root A x+ B y", 2, 20, "orient needs two axes"),
    ("position root A B .5\nmove rot 1 0 0", 2, 6, "did you mean root"),
    ("position root A rknee .5\nposition rknee A B 0", 1, 17, "used before it exists: it is made at line 2"),
    ("move root 1 0 0\nposition root A B 0", 1, 6, "does not exist yet; it is made at line 2"),
    ("position root A B thigh", 1, 19, "undefined parameter 'thigh'"),
    ("param thigh 15\nposition root A B thig", 2, 19, "did you mean thigh"),
    ("position root A B 1/0", 1, 19, "division by zero"),
    ("param z 0\nposition root A B (1/z)", 2, 19, "division by zero"),
    ("position root A B (1+", 1, 19, "not closed"),
    ("position root A B 1)", 1, 20, "without its"),
    ("position root A B foo(2)", 1, 19, "not a function"),
    ("position 3x A B 0", 1, 10, "not a valid marker name"),
    ("position x+ A B 0", 1, 10, "not the axis"),
    ("units furlongs", 1, 7, "unknown unit"),
    ("units in\nunits mm", 2, 1, "declared twice"),
    ("param a 1\nparam a 2", 2, 7, "declared twice"),
    ("param sin 1", 1, 7, "built-in"),
    ("singular sometimes", 1, 10, "unknown singular policy"),
    ("position k A B 0\norient k A y- B z+ policy=maybe", 2, 27, "unknown singular policy"),
    ("position k A B 0\norient k A y- B z+ colour=red", 2, 20, "unknown option"),
    ("joint a b\n", 1, 7, "not a joint"),
    ("joint a b ZZX", 1, 11, "not an Euler sequence"),
    ("angles out lab a QQQ", 1, 18, "not an Euler sequence"),
    ("pass 1\npass 1", 2, 6, "declared twice"),
    ("joint a\njoint a", 2, 7, "declared twice"),
    ("copy a", 1, 6, "copy takes 2 arguments"),
])
def test_errors_name_line_column_and_cause(text, line, col, words):
    with pytest.raises(mt.ScriptError) as info:
        mt.parse_script(text, source="leg.mcs")
    e = info.value
    assert words in e.message
    assert (e.line, e.column) == (line, col), str(e)
    assert str(e).startswith(f"leg.mcs:{line}:{col}: ")


def test_comments_and_blank_lines():
    s = mt.parse_script("# a script\n\n   \nposition root A B .5  # mid\n# end")
    assert len(s.commands) == 1 and s.commands[0].line == 4 and s.commands[0].column == 1


def test_commands_know_what_they_read():
    s = mt.parse_script(CHAPTER)
    assert s.commands[0].reads() == ["RHIP", "LHIP"]
    assert s.commands[1].reads() == ["root", "RHIP", "LBAK"]
    assert s.defined() == ["root", "rhips", "rknee", "rankle"]


def test_conditional_commands():
    s = mt.parse_script("position sacr LPSI RPSI .5 unless=SACR\ncopy sacr SACR if=SACR")
    assert s.commands[0].unless == ("SACR",) and s.commands[1].when == ("SACR",)
    assert s.commands[0].applies({"LPSI": 1}) and not s.commands[0].applies({"SACR": 1})


def test_load_script_errors_name_the_file(tmp_path):
    p = tmp_path / "bad.mcs"
    p.write_bytes(b"\xff\xfe junk")
    with pytest.raises(mt.ScriptError, match="bad.mcs"):
        mt.load_script(p)
    with pytest.raises(mt.ScriptError, match="cannot read"):
        mt.load_script(tmp_path / "missing.mcs")


WORDS = st.sampled_from(["position", "move", "orient", "rotate", "copy", "chord", "param", "units", "pass",
                         "joint", "angles", "singular", "x+", "Y-", "z", "root", "RHIP", "1", "-2.5", "(",
                         ")", "1/0", "#", ",", ".", "=", "policy=hold", "tol=", "a*b", "9**9**9", "in"])


@settings(max_examples=400, deadline=None)
@given(st.text(max_size=200))
def test_arbitrary_text_gives_a_script_or_a_script_error(text):
    try:
        s = mt.parse_script(text)
    except mt.ScriptError as e:
        assert isinstance(e.line, int) and isinstance(e.column, int) and e.message
    else:
        assert isinstance(s, mt.script.Script)


@settings(max_examples=400, deadline=None)
@given(st.lists(st.lists(WORDS, max_size=7).map(" ".join), max_size=8).map("\n".join))
def test_wordy_nonsense_gives_a_script_or_a_script_error(text):
    try:
        mt.parse_script(text)
    except mt.ScriptError as e:
        assert e.line >= 0 and e.message


def test_the_parser_checks_its_arguments_without_the_numeric_modules():
    # the parser's own imports are the language's words (tokens), not frames, singular, trial or angles
    import ast

    import mocaptutor.script.parser as parser
    import mocaptutor.tokens as tokens

    def imported(module):
        tree = ast.parse(open(module.__file__).read())
        return {(n.module or "") for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)} | \
               {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}

    numeric = {"numpy", "scipy", "..frames", "..singular", "..trial", "..angles", "frames", "singular", "trial", "angles"}
    assert not imported(parser) & numeric, imported(parser) & numeric
    assert imported(tokens) <= {"__future__", "typing"}
    # and the numeric modules use the same definitions
    from mocaptutor import angles, frames, singular, trial
    assert frames.parse_axis is tokens.parse_axis and singular.POLICIES is tokens.POLICIES
    assert trial.normalize_units is tokens.normalize_units and angles.check_sequence is tokens.check_sequence
