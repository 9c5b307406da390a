"""The library loader (fmuexport/loading): layouts, the MODELICAPATH, versions and ``uses``,
lazy loading, the parse cache, errors; then the Modelica Standard Library from ``../shared/msl``
(skipped, saying so, where it is absent).
"""

from __future__ import annotations

import dataclasses
import os
import threading
from pathlib import Path

import pytest

from fmuexport.errors import ExportError
from fmuexport.loading import ClassEntry, LoadError, Loader, ParseCache, default_directory, split_name
from fmuexport.loading import cache as cache_module
from fmuexport.loading import loader as loader_module
from fmuexport.syntax import ast, parse

ROOT = Path(__file__).resolve().parents[1]


def _shared() -> Path:
    """``../shared`` beside the repository's root; in a git worktree, beside the main checkout's."""
    candidates = [ROOT.parent / "shared"]
    git = ROOT / ".git"
    if git.is_file():  # a worktree: "gitdir: <main>/.git/worktrees/<name>"
        candidates.append(Path(git.read_text().split("gitdir:", 1)[1].strip()).parents[2].parent / "shared")
    return next((c for c in candidates if c.is_dir()), candidates[0])


MSL = _shared() / "msl"
needs_msl = pytest.mark.skipif(not (MSL / "Modelica" / "package.mo").is_file(),
                               reason=f"the Modelica Standard Library is not at {MSL} (it comes with ../shared/msl)")


def write(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root


def library(root: Path, name: str = "Lib", version: str | None = "1.0", uses: str = "") -> Path:
    """A small library stored as directories: ``name`` with a nested package ``Sub`` (a directory),
    ``Models`` (a file), ``Broken`` (a file that does not parse) and a class in its package.mo."""
    annotation = ", ".join(x for x in (f'version = "{version}"' if version else "", uses) if x)
    annotation = f"  annotation({annotation});\n" if annotation else ""
    return write(root, {
        f"{name}/package.mo": f"within;\npackage {name}\n  model Inline end Inline;\n  constant Real k = 1;\n"
                              f"{annotation}end {name};\n",
        f"{name}/package.order": "Sub\nk\nModels\nInline\n",
        f"{name}/Models.mo": f"within {name};\npackage Models\n  model A Real x; end A;\n  model B extends A; end B;\n"
                             "end Models;\n",
        f"{name}/Sub/package.mo": f"within {name};\npackage Sub\nend Sub;\n",
        f"{name}/Sub/C.mo": f"within {name}.Sub;\nmodel C\n  {name}.Models.A a;\nend C;\n",
        f"{name}/Broken.mo": f"within {name};\nmodel Broken\n  Real x\nend Broken;\n",
    })


EVERY_LINE = "model M\n" + "".join(f"  Real x{i}(start = {i}) = sin(time * {i}) annotation(Dialog);\n"
                                  for i in range(40)) + "end M;\n"


@pytest.fixture
def cache_dir(tmp_path) -> Path:
    return tmp_path / "cache"


def loader_for(tmp_path, *files, path=(), **kwargs) -> Loader:
    kwargs.setdefault("cache_dir", tmp_path / "cache")
    return Loader(files=[str(f) for f in files], modelica_path=[str(p) for p in path], **kwargs)


# ------------------------------------------------------------------------------------------------
# Layouts


def test_a_package_stored_as_directories(tmp_path):
    root = library(tmp_path / "libs")
    loader = loader_for(tmp_path, path=[root])
    c = loader.find("Lib.Sub.C")
    assert isinstance(c, ClassEntry)
    assert (c.name, c.qualified_name, c.file) == ("C", "Lib.Sub.C", str(root / "Lib" / "Sub" / "C.mo"))
    assert c.definition.name == "C" and c.definition.restriction == "model"
    assert c.parent.qualified_name == "Lib.Sub" and c.parent.directory == root / "Lib" / "Sub"
    assert c.parent.parent is loader.top("Lib") and loader.top("Lib").parent is None
    b = loader.find("Lib.Models.B")
    assert (b.file, b.stored_as, b.definition.composition.elements[0].base) == (
        str(root / "Lib" / "Models.mo"), "element", ast.Name(("A",)))
    assert loader.find("Lib.Inline").file == str(root / "Lib" / "package.mo")
    assert loader.find(".Lib.Sub") is loader.find("Lib.Sub")  # a leading dot is the top level


def test_members_in_package_order_then_as_stored(tmp_path):
    root = library(tmp_path / "libs")
    write(root, {"Lib/Extra.mo": "within Lib;\nmodel Extra end Extra;\n"})
    top = loader_for(tmp_path, path=[root]).top("Lib")
    # package.order (k is a constant, not a class), then package.mo's classes, then the files by name
    assert [m.name for m in top.members()] == ["Sub", "Models", "Inline", "Broken", "Extra"]
    assert [m.name for m in top.member("Models").members()] == ["A", "B"]
    assert top.member("k") is None and top.member("Nope") is None
    assert top.member("Sub") is top.member("Sub")


def test_a_library_in_a_single_file(tmp_path):
    write(tmp_path / "libs", {"Single.mo": "package Single\n  package P\n    model M end M;\n  end P;\nend Single;\n"})
    loader = loader_for(tmp_path, path=[tmp_path / "libs"])
    m = loader.find("Single.P.M")
    assert (m.file, m.parent.stored_as, m.definition.name) == (str(tmp_path / "libs" / "Single.mo"), "element", "M")
    assert loader.files_read == [str(tmp_path / "libs" / "Single.mo")]


@pytest.mark.parametrize(("files", "name", "message"), [
    ({"Lib/package.mo": "package Lib end Lib;", "Lib/X.mo": "within Other;\nmodel X end X;"}, "Lib.X",
     "Lib/X.mo:1:8: says 'within Other;', but is stored in the package Lib: it must say 'within Lib;'"),
    ({"Lib/package.mo": "package Lib end Lib;", "Lib/X.mo": "model X end X;"}, "Lib.X",
     "Lib/X.mo:1:1: has no 'within Lib;' clause, but is stored in the package Lib"),
    ({"Lib/package.mo": "package Lib end Lib;", "Lib/X.mo": "within Lib;\nmodel Y end Y;"}, "Lib.X",
     "Lib/X.mo:2:1: defines the class 'Y', but is stored in the package Lib as 'X': the file or directory name "
     "and the class name must be the same"),
    ({"Lib/package.mo": "package Lib end Lib;", "Lib/X.mo": "within Lib;\nmodel X end X;\nmodel Z end Z;"},
     "Lib.X", "Lib/X.mo:3:1: defines a second class, 'Z': a file of a library defines one class, 'X'"),
    ({"Lib/package.mo": "within Lib;\npackage Lib end Lib;"}, "Lib",
     "Lib/package.mo:1:8: says 'within Lib;', but is stored as a top-level class: it must have no 'within' name"),
    ({"Lib/package.mo": "package Lib end Lib;", "Lib/X.mo": "within Lib;\n"}, "Lib.X",
     "Lib/X.mo:1:1: defines no class, but is where the class Lib.X is stored"),
    ({"Lib/package.mo": "package Lib end Lib;", "Lib/X.mo": "within Lib;\nmodel X\n  Real x\nend X;"}, "Lib.X",
     "Lib/X.mo:4:1: expected ';' after the component declaration, found 'end'"),
    ({"Lib/package.mo": "package Lib end Lib;", "Lib/X.mo": b"within Lib;\nmodel X \"\xff\" end X;"}, "Lib.X",
     "Lib/X.mo:2:10: not UTF-8 text (byte 0xff): Modelica files are UTF-8"),
    ({"Lib/package.mo": "package Lib end Lib;", "Lib/X.mo": "within Lib; model X end X;", "Lib/X/package.mo":
      "within Lib; package X end X;"}, "Lib.X", "the package Lib stores the class 'X' twice: as"),
    ({"Lib/package.mo": "package Lib model X end X; end Lib;", "Lib/X.mo": "within Lib; model X end X;"}, "Lib.Y",
     "class 'Lib.Y' not found: Lib has no class 'Y' (looked in the directory"),
])
def test_a_file_that_does_not_belong_where_it_is_stored(tmp_path, files, name, message):
    root = tmp_path / "libs"
    for file, text in files.items():
        (root / file).parent.mkdir(parents=True, exist_ok=True)
        (root / file).write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(LoadError) as info:
        _ = loader_for(tmp_path, path=[root]).find(name).definition
    assert str(info.value).replace(str(root) + os.sep, "").startswith(message), str(info.value)
    assert isinstance(info.value, ExportError)


def test_a_class_defined_both_in_package_mo_and_as_a_file_is_reported_when_listed(tmp_path):
    write(tmp_path / "libs", {"Lib/package.mo": "package Lib model X end X; end Lib;",
                              "Lib/X.mo": "within Lib; model X end X;"})
    with pytest.raises(LoadError, match=r"the class Lib.X is defined twice: in .*package.mo and as .*X.mo"):
        loader_for(tmp_path, path=[tmp_path / "libs"]).top("Lib").members()


# ------------------------------------------------------------------------------------------------
# The MODELICAPATH, the files given, versions


def test_modelicapath_from_the_environment_in_order(tmp_path, monkeypatch):
    library(tmp_path / "first", version="1.0")
    library(tmp_path / "second", version="2.0")
    write(tmp_path / "second", {"Other.mo": "package Other end Other;"})
    monkeypatch.setenv("MODELICAPATH", os.pathsep.join([str(tmp_path / "missing"), str(tmp_path / "first"),
                                                        "", str(tmp_path / "second")]))
    loader = Loader(cache_dir=False)
    assert loader.modelica_path == [tmp_path / "missing", tmp_path / "first", tmp_path / "second"]
    assert loader.top("Lib").file == str(tmp_path / "first" / "Lib" / "package.mo")
    assert loader.top("Other").file == str(tmp_path / "second" / "Other.mo")
    assert loader.top("Nope") is None
    monkeypatch.delenv("MODELICAPATH")
    assert Loader(cache_dir=False).modelica_path == []


def test_the_files_given_shadow_the_path(tmp_path):
    library(tmp_path / "path")
    mine = write(tmp_path / "mine", {"Lib/package.mo": "package Lib model Mine end Mine; end Lib;",
                                     "models.mo": "model M Lib.Mine m; end M;\nmodel N end N;\n"})
    loader = loader_for(tmp_path, mine / "Lib", mine / "models.mo", path=[tmp_path / "path"])
    assert loader.find("Lib.Mine").file == str(mine / "Lib" / "package.mo")
    with pytest.raises(LoadError, match="Lib has no class 'Sub'"):
        loader.find("Lib.Sub")  # the given Lib hides the whole Lib of the path
    assert [loader.find(n).file for n in ("M", "N")] == [str(mine / "models.mo")] * 2
    assert loader.files_read[0] == str(mine / "models.mo")


def test_a_file_given_inside_a_package_loads_its_package(tmp_path):
    root = library(tmp_path / "libs")
    loader = loader_for(tmp_path, root / "Lib" / "Sub" / "C.mo")
    assert loader.find("Lib.Sub.C").file == str(root / "Lib" / "Sub" / "C.mo")
    assert loader.find("Lib.Models.A").definition.name == "A"
    stray = write(tmp_path / "stray", {"X.mo": "within Lib.Sub;\nmodel X end X;"})
    with pytest.raises(LoadError, match=r"X.mo:1:8: says 'within Lib.Sub;', but is not stored in the directory of "
                                        r"the package Lib.Sub"):
        loader_for(tmp_path, stray / "X.mo")


@pytest.mark.parametrize(("make", "message"), [
    (lambda t: t / "nothing.mo", "nothing.mo: no such file or directory"),
    (lambda t: write(t, {"plain/readme.txt": "x"}) / "plain",
     "plain: not a Modelica package: a package directory holds a package.mo"),
    (lambda t: write(t, {"notes.txt": "model M end M;"}) / "notes.txt", "notes.txt: not a Modelica file"),
    (lambda t: write(t, {"bad.mo": "this is not Modelica"}) / "bad.mo",
     "bad.mo:1:1: expected a class definition at the top level of the file, found 'this'"),
    (lambda t: write(t, {"empty.mo": "// nothing\n"}) / "empty.mo", "empty.mo:1:1: defines no class"),
])
def test_bad_paths_given(tmp_path, make, message):
    path = make(tmp_path)
    with pytest.raises(LoadError) as info:
        loader_for(tmp_path, path)
    assert str(info.value).replace(str(tmp_path) + os.sep, "").startswith(message), str(info.value)


def test_the_same_top_level_class_given_twice(tmp_path):
    write(tmp_path, {"a.mo": "model M end M;", "b.mo": "model M end M;"})
    with pytest.raises(LoadError, match="the top-level class 'M' is given twice: in .*a.mo and in .*b.mo"):
        loader_for(tmp_path, tmp_path / "a.mo", tmp_path / "b.mo")


@pytest.mark.parametrize(("name", "message"), [
    ("Nope.X", "class 'Nope.X' not found: there is no top-level class 'Nope' in the files given (none) nor on "
               "the MODELICAPATH ({path}; looked for Nope/package.mo, Nope.mo and versioned 'Nope <version>' ones)"),
    ("Lib.Nope", "class 'Lib.Nope' not found: Lib has no class 'Nope' (looked in the directory {path}/Lib and "
                 "in {path}/Lib/package.mo)"),
    ("Lib.Models.A.Nope", "class 'Lib.Models.A.Nope' not found: Lib.Models.A has no class 'Nope' (looked in its "
                          "definition at {path}/Lib/Models.mo:3:3)"),
    ("Lib..X", "'Lib..X' is not a class name (identifiers separated by dots, 'A.B.C')"),
    ("", "'' is not a class name"),
])
def test_a_class_not_found_says_which_part_is_missing_and_where_it_looked(tmp_path, name, message):
    root = library(tmp_path / "libs")
    with pytest.raises(LoadError) as info:
        loader_for(tmp_path, path=[root]).find(name)
    assert str(info.value).startswith(message.format(path=root))


def test_names_with_quoted_identifiers():
    assert split_name(".A.'b.c'.D") == ["A", "'b.c'", "D"]


def test_versions_side_by_side_the_highest_by_default(tmp_path):
    library(tmp_path / "p", version="1.0")
    (tmp_path / "p" / "Lib").rename(tmp_path / "p" / "Lib 1.0")
    library(tmp_path / "p", version="2.0")
    (tmp_path / "p" / "Lib").rename(tmp_path / "p" / "Lib 2.0")
    write(tmp_path / "p", {"Lib 1.5.mo": 'package Lib annotation(version = "1.5"); end Lib;'})
    loader = loader_for(tmp_path, path=[tmp_path / "p"])
    assert loader.top("Lib").file == str(tmp_path / "p" / "Lib 2.0" / "package.mo")
    assert loader.find("Lib.Sub.C").qualified_name == "Lib.Sub.C"  # within Lib; in "Lib 2.0/"


@pytest.mark.parametrize(("wanted", "chosen"), [("1.0", "a"), ("2.0", "b"), ("1.5", "b")])
def test_uses_picks_the_version_on_the_path(tmp_path, wanted, chosen):
    library(tmp_path / "a", version="1.0")
    library(tmp_path / "b", version="2.0")
    text = (tmp_path / "b" / "Lib" / "package.mo").read_text()
    (tmp_path / "b" / "Lib" / "package.mo").write_text(text.replace('version = "2.0"', 'version = "2.0", '
                                                                    'conversion(noneFromVersion = "1.5")'))
    user = write(tmp_path / "user", {"M.mo": f'model M Lib.Sub.C c; annotation(uses(Lib(version = "{wanted}")));'
                                             " end M;"})
    loader = loader_for(tmp_path, user / "M.mo", path=[tmp_path / "a", tmp_path / "b"])
    loader.find("M")
    assert loader.find("Lib.Sub.C").file == str(tmp_path / chosen / "Lib" / "Sub" / "C.mo")


def test_a_uses_mismatch_names_both_versions_and_files(tmp_path):
    library(tmp_path / "p", version="1.0")
    user = write(tmp_path / "user", {"M.mo": 'model M annotation(uses(Lib(version = "3.0"))); end M;'})
    loader = loader_for(tmp_path, user / "M.mo", path=[tmp_path / "p"])
    loader.find("M")
    with pytest.raises(LoadError) as info:
        loader.find("Lib.Sub")
    assert str(info.value) == (f"M uses Lib version 3.0 (annotation uses in {user / 'M.mo'}), but the Lib loaded is "
                               f"version 1.0 ({tmp_path / 'p' / 'Lib' / 'package.mo'}): put Lib 3.0 on the "
                               "MODELICAPATH (as Lib/ or 'Lib 3.0/')")


def test_a_uses_mismatch_is_found_also_when_the_library_was_loaded_first(tmp_path):
    library(tmp_path / "p", version="1.0")
    library(tmp_path / "p", name="Other", version="1.0", uses='uses(Lib(version = "2.0"))')
    loader = loader_for(tmp_path, path=[tmp_path / "p"])
    loader.find("Lib.Sub")
    with pytest.raises(LoadError, match=r"Other uses Lib version 2.0 .* but the Lib loaded is version 1.0"):
        loader.find("Other")


def test_a_used_library_without_a_version_does_not_satisfy_uses(tmp_path):
    library(tmp_path / "p", version=None)
    user = write(tmp_path / "user", {"M.mo": 'model M annotation(uses(Lib(version = "1.0"))); end M;'})
    loader = loader_for(tmp_path, user / "M.mo", path=[tmp_path / "p"])
    loader.find("M")
    with pytest.raises(LoadError, match="the Lib loaded is without a version annotation"):
        loader.find("Lib")


# ------------------------------------------------------------------------------------------------
# Lazy loading


def test_only_the_files_of_the_classes_asked_for_are_read(tmp_path):
    root = library(tmp_path / "libs")
    loader = loader_for(tmp_path, path=[root])
    c = loader.find("Lib.Sub.C")
    assert loader.files_read == [str(root / "Lib" / "package.mo")]  # Lib's, for its version annotations
    assert not c.loaded
    assert c.definition.name == "C" and c.loaded
    assert loader.files_read == [str(root / "Lib" / "package.mo"), str(root / "Lib" / "Sub" / "C.mo")]
    loader.find("Lib").members()  # listing a package reads none of its members' files
    assert len(loader.files_read) == 2
    with pytest.raises(LoadError, match=r"Broken.mo:4:1: expected ';'"):
        _ = loader.find("Lib.Broken").definition  # the broken file matters only when it is asked for


# ------------------------------------------------------------------------------------------------
# The parse cache


def counting_parses(monkeypatch) -> list[str]:
    parsed: list[str] = []
    real = loader_module.parse_bytes

    def parse_bytes(data, file):
        parsed.append(file)
        return real(data, file)

    monkeypatch.setattr(loader_module, "parse_bytes", parse_bytes)
    return parsed


def test_the_cache_is_hit_the_second_time(tmp_path, monkeypatch, cache_dir):
    root = library(tmp_path / "libs")
    parsed = counting_parses(monkeypatch)
    first = loader_for(tmp_path, path=[root]).find("Lib.Sub.C").definition
    assert len(parsed) == 2
    second_loader = loader_for(tmp_path, path=[root])
    second = second_loader.find("Lib.Sub.C").definition
    assert len(parsed) == 2 and second == first
    assert second_loader.files_read == [str(root / "Lib" / "package.mo"), str(root / "Lib" / "Sub" / "C.mo")]
    assert sorted(p.suffix for p in cache_dir.rglob("*") if p.is_file()) == [".pickle", ".pickle"]


def test_the_cache_is_keyed_by_content_and_by_the_parser(tmp_path, monkeypatch):
    root = library(tmp_path / "libs")
    parsed = counting_parses(monkeypatch)
    _ = loader_for(tmp_path, path=[root]).find("Lib.Sub.C").definition
    c = root / "Lib" / "Sub" / "C.mo"
    c.write_text(c.read_text().replace("a;", "a \"the A\";"))
    assert loader_for(tmp_path, path=[root]).find("Lib.Sub.C").definition.composition.elements[0].description == \
        "the A"
    assert parsed[2:] == [str(c)]
    monkeypatch.setattr(cache_module, "version", lambda: "another parser")
    _ = loader_for(tmp_path, path=[root]).find("Lib.Sub.C").definition
    assert parsed[3:] == [str(root / "Lib" / "package.mo"), str(c)]


def test_cached_spans_name_the_file_where_it_is_now(tmp_path):
    library(tmp_path / "one")
    library(tmp_path / "two")
    _ = loader_for(tmp_path, path=[tmp_path / "one"]).find("Lib.Sub.C").definition
    c = loader_for(tmp_path, path=[tmp_path / "two"]).find("Lib.Sub.C").definition
    where = str(tmp_path / "two" / "Lib" / "Sub" / "C.mo")
    assert c.span == ast.Span(where, 2, 1)
    assert c.composition.elements[0].span == ast.Span(where, 3, 16)


def test_a_corrupt_cache_entry_is_ignored_and_rewritten(tmp_path, monkeypatch, cache_dir):
    root = library(tmp_path / "libs")
    first = loader_for(tmp_path, path=[root]).find("Lib.Sub.C").definition
    entries = sorted(cache_dir.rglob("*.pickle"))
    for entry in entries:
        entry.write_bytes(b"\x80\x05garbage")
    parsed = counting_parses(monkeypatch)
    assert loader_for(tmp_path, path=[root]).find("Lib.Sub.C").definition == first
    assert len(parsed) == 2
    assert all(entry.read_bytes() != b"\x80\x05garbage" for entry in entries)
    assert loader_for(tmp_path, path=[root]).find("Lib.Sub.C").definition == first and len(parsed) == 2


def test_a_cache_entry_holding_anything_but_syntax_is_not_unpickled(tmp_path):
    cache = ParseCache(tmp_path)
    data = b"model M end M;"
    path = cache._path(cache.key(data))
    path.parent.mkdir(parents=True)
    path.write_bytes(b"cos\nsystem\n(S'echo hacked'\ntR.")  # os.system("echo hacked") if unpickled freely
    assert cache.load(data, "m.mo") is None


def test_an_unwritable_or_missing_cache_directory_only_costs_parsing(tmp_path):
    root = library(tmp_path / "libs")
    blocked = tmp_path / "blocked"
    blocked.write_text("a file where the cache directory would be")
    for where in (blocked / "cache", False):
        loader = loader_for(tmp_path, path=[root], cache_dir=where)
        assert loader.find("Lib.Sub.C").definition.name == "C"


def test_cache_writers_racing_for_one_entry_leave_it_whole(tmp_path):
    data = EVERY_LINE.encode()
    definition = parse(EVERY_LINE, "m.mo")
    expected = dataclasses.replace(definition, file="elsewhere.mo")
    seen = []

    def writer():
        cache = ParseCache(tmp_path / "c")  # one per writer, as separate processes would have
        for _ in range(10):
            cache.store(data, definition)
            seen.append(cache.load(data, "elsewhere.mo"))

    threads = [threading.Thread(target=writer) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(seen) == 40 and all(loaded == expected for loaded in seen)
    assert [p.suffix for p in (tmp_path / "c").rglob("*") if p.is_file()] == [".pickle"]


def test_the_default_cache_directory(monkeypatch, tmp_path):
    monkeypatch.setenv("HEXLOW_CACHE_DIR", str(tmp_path / "h"))
    assert default_directory() == tmp_path / "h"
    monkeypatch.delenv("HEXLOW_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert default_directory() == tmp_path / "x" / "hexlow" / "parsed"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert default_directory() == Path.home() / ".cache" / "hexlow" / "parsed"


# ------------------------------------------------------------------------------------------------
# The Modelica Standard Library


def _resolve(loader: Loader, scope: ClassEntry, name: ast.Name | ast.ComponentRef) -> ClassEntry | None:
    """The class a name written in ``scope`` denotes, as far as classes go (lexical scopes,
    imports, the top level; ``Modelica.Constants.pi`` gives ``Modelica.Constants``)."""
    parts = [p.name for p in name.parts] if isinstance(name, ast.ComponentRef) else list(name.parts)
    found = None
    if not name.fully_qualified:
        level = scope
        while level is not None and found is None:
            found = level.member(parts[0]) or _imported(loader, level, parts[0])
            level = level.parent
    found = found or loader.top(parts[0])
    for part in parts[1:] if found else ():
        deeper = found.member(part)
        if deeper is None:
            break
        found = deeper
    return found


def _imported(loader: Loader, scope: ClassEntry, name: str) -> ClassEntry | None:
    composition = scope.definition.composition
    for element in composition.elements if composition else ():
        if not isinstance(element, ast.Import):
            continue
        target = str(element.name)
        if (element.kind == "renamed" and element.alias == name) or (
                element.kind == "qualified" and element.name.parts[-1] == name):
            return loader.find(target)
        if (element.kind == "unqualified" or (element.kind == "multiple" and name in element.names)):
            member = loader.find(target).member(name)
            if member is not None:
                return member
    return None


def _walk(loader: Loader, start: ClassEntry) -> set[str]:
    """Every class that ``start`` needs by its types, bases and functions, read as a flattener
    would read them: a sketch of the next stage, to count the files it makes the loader parse."""
    seen: set[str] = set()
    todo = [start]
    while todo:
        entry = todo.pop()
        if entry.qualified_name in seen:
            continue
        seen.add(entry.qualified_name)
        definition = entry.definition
        names = []
        if definition.base is not None:
            names.append(definition.base)
        if definition.composition is not None:
            for element in definition.composition.elements:
                if isinstance(element, ast.Extends):
                    names.append(element.base)
                elif isinstance(element, ast.Component):
                    names.append(element.type_name)
            stack = [definition.composition]
            while stack:  # the functions called, anywhere in the body
                node = stack.pop()
                if isinstance(node, ast.Call):
                    names.append(node.function)
                if isinstance(node, tuple):
                    stack.extend(node)
                elif dataclasses.is_dataclass(node) and not isinstance(node, (ast.Span, ast.Annotation)):
                    stack.extend(getattr(node, f.name) for f in dataclasses.fields(node))
        for name in names:
            if name.parts[0] in ("Real", "Integer", "Boolean", "String", "StateSelect", "der", "initial", "pre",
                                 "size", "sum", "abs", "sqrt", "homotopy", "smooth", "noEvent", "assert", "min",
                                 "max", "fill", "zeros", "ones", "edge", "sample", "reinit", "terminate",
                                 "semiLinear", "integer", "ceil", "floor", "sign", "mod", "rem", "div", "cardinality"):
                continue
            found = _resolve(loader, entry, name)
            if found is not None:
                todo.append(found)
    return seen


@needs_msl
def test_an_msl_example_is_found_and_reads_a_few_files(tmp_path):
    loader = loader_for(tmp_path, path=[MSL])
    example = loader.find("Modelica.Blocks.Examples.PID_Controller")
    assert (example.name, example.qualified_name) == ("PID_Controller", "Modelica.Blocks.Examples.PID_Controller")
    assert example.file == str(MSL / "Modelica" / "Blocks" / "package.mo")
    assert example.definition.composition.elements[0] == ast.Extends(ast.Name(("Modelica", "Icons", "Example")))
    classes = _walk(loader, example)
    assert {"Modelica.Blocks.Continuous.LimPID", "Modelica.Mechanics.Rotational.Components.Inertia",
            "Modelica.Blocks.Sources.KinematicPTP", "Modelica.Units.SI.Angle"} <= classes
    files = {Path(f).relative_to(MSL).as_posix() for f in loader.files_read}
    assert {"Modelica/package.mo", "Modelica/Blocks/Continuous.mo", "Modelica/Mechanics/Rotational/package.mo",
            "Modelica/Units.mo"} <= files
    assert len(files) < 60, sorted(files)  # of the library's 2553 (39 when written)


@needs_msl
def test_the_msl_versions_and_its_uses(tmp_path):
    loader = loader_for(tmp_path, path=[MSL])
    loader.find("Modelica.ComplexMath")
    assert loader.find("Complex").file == str(MSL / "Complex.mo")  # Modelica uses Complex 4.1.0
    assert loader.find("ModelicaServices.Machine").qualified_name == "ModelicaServices.Machine"
    user = write(tmp_path, {"Old.mo": 'model Old annotation(uses(Modelica(version = "4.0.0"))); end Old;',
                            "Older.mo": 'model Older annotation(uses(Modelica(version = "3.2.3"))); end Older;'})
    ok = loader_for(tmp_path, user / "Old.mo", path=[MSL])
    ok.find("Old")
    assert ok.find("Modelica.Blocks").name == "Blocks"  # 4.1.0 needs no conversion from 4.0.0
    old = loader_for(tmp_path, user / "Older.mo", path=[MSL])
    old.find("Older")
    with pytest.raises(LoadError, match=r"Older uses Modelica version 3.2.3 .* but the Modelica loaded is version "
                                        r"4.1.0 \(.*Modelica/package.mo\)"):
        old.find("Modelica.Blocks")


@needs_msl
def test_the_msl_given_as_a_directory_as_the_issue_gives_it(tmp_path):
    loader = loader_for(tmp_path, MSL / "Modelica")
    assert loader.find("Modelica.Electrical.Analog.Examples.CauerLowPassAnalog").definition.name == \
        "CauerLowPassAnalog"
    assert loader.top("Complex") is None  # not given, and no MODELICAPATH


@needs_msl
def test_a_cached_msl_example_is_loaded_without_parsing(tmp_path, monkeypatch):
    # What the cache saves in time is measured by the benchmark (bench/parse_cache.py), not here.
    def load():
        loader = loader_for(tmp_path, path=[MSL])
        _walk(loader, loader.find("Modelica.Blocks.Examples.PID_Controller"))
        return loader.files_read

    parsed = counting_parses(monkeypatch)
    files = load()
    assert sorted(parsed) == sorted(files)
    parsed.clear()
    assert load() == files
    assert parsed == []


def _every_class(entry: ClassEntry) -> int:
    _ = entry.definition
    return 1 + sum(_every_class(member) for member in entry.members())


@pytest.mark.slow
@needs_msl
def test_every_class_of_the_msl_is_where_its_file_says(tmp_path):
    loader = loader_for(tmp_path, path=[MSL])
    assert sum(_every_class(loader.top(name)) for name in ("Modelica", "ModelicaServices", "Complex")) > 6000
    assert len(loader.files_read) == len(list(MSL.rglob("*.mo")))


@pytest.mark.parametrize("package", ["modelica/HexLow", "tests/models/ExporterTests", "tests/models/UserModels"])
def test_every_class_of_the_project_libraries_loads(tmp_path, package):
    loader = loader_for(tmp_path, ROOT / package)
    assert _every_class(loader.top(Path(package).name)) > 10


def test_the_stage_imports_the_parser_and_the_errors_and_nothing_else_of_the_exporter():
    import ast as python_ast

    found = []
    for path in sorted((ROOT / "fmuexport" / "loading").glob("*.py")):
        for node in python_ast.walk(python_ast.parse(path.read_text(encoding="utf-8"))):
            modules = ([a.name for a in node.names] if isinstance(node, python_ast.Import) else
                       [node.module] if isinstance(node, python_ast.ImportFrom) and node.module else [])
            found += [f"{path.name}: {m}" for m in modules if m.split(".")[0] == "fmuexport"
                      and m != "fmuexport.errors" and m.split(".")[1] not in ("syntax", "loading")]
    assert not found
