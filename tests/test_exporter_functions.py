"""User functions compiled to C (fmuexport/functions.py): what is refused says where and what."""

from __future__ import annotations

import pytest

from fmuexport.errors import ExportError
from fmuexport.export import read_model

MODELS = """package Funcs
  function fact "recursive"
    input Real n;
    output Real y;
  algorithm
    if n <= 1 then
      y := 1;
      return;
    end if;
    y := n * fact(n - 1);
  end fact;
  function linked "external C code from a library"
    input Real x;
    output Real y;
  external "C" y = libFunction(x) annotation(Library = "userlib");
  end linked;
  function sumTo "a while loop"
    input Real n;
    output Real s;
  protected
    Real k;
  algorithm
    s := 0;
    k := 1;
    while k <= n loop
      s := s + k;
      k := k + 1;
    end while;
  end sumTo;
  model Recursive
    Real y = fact(3 + time);
  end Recursive;
  model Linked
    Real y = linked(time);
  end Linked;
  model Loop
    Real y = sumTo(4);
  end Loop;
end Funcs;
"""


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    path = tmp_path_factory.mktemp("funcs") / "Funcs.mo"
    path.write_text(MODELS)
    return path


@pytest.mark.parametrize("model, construct", [
    ("Recursive", "Funcs.fact calls itself"),
    ("Linked", "a Library annotation"),
])
def test_refusals_name_the_file_the_function_and_the_construct(library, model, construct):
    with pytest.raises(ExportError) as error:
        read_model([library], f"Funcs.{model}")
    assert str(library) in str(error.value) and construct in str(error.value), str(error.value)


def test_a_function_becomes_one_c_function(library):
    from fmuexport.backend.codegen import generate_model

    code = generate_model(read_model([library], "Funcs.Loop"))
    assert code.count("static double hx_f_Funcs_sumTo(double m_n) {") == 1
    assert "while ((m_k <= m_n)) {" in code
    assert "R(vr_y) = hx_f_Funcs_sumTo(4.0);" in code
