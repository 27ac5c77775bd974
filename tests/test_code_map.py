"""docs/code.md, the map of where each job of the code lives, is what the modules' docstrings give."""

from __future__ import annotations

from workflows import code_map


def test_the_code_map_is_not_stale():
    assert code_map.OUTPUT.read_text() == code_map.render(), (
        f"docs/code.md is stale: regenerate it with `{code_map.COMMAND}`"
    )


def test_every_package_is_on_the_map_and_every_module_says_what_it_is_for():
    assert code_map.unlisted_packages() == []
    assert "(no docstring)" not in code_map.render()


def test_a_module_without_a_docstring_would_show(tmp_path):
    module = tmp_path / "bare.py"
    module.write_text("x = 1\n")
    assert code_map.summary_line(module) == "(no docstring)"
    module.write_text('"""First paragraph,\nover two lines.\n\nMore."""\n')
    assert code_map.summary_line(module) == "First paragraph, over two lines."
