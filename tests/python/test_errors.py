"""Status codes and exceptions carry the library's own table and messages."""

import ctypes

import magswim as ms


def test_status_table_is_the_librarys():
    lib = ms.lib
    lib.ms_status_name.restype = ctypes.c_char_p
    for s in ms.Status:
        assert lib.ms_status_name(int(s)).decode() == "MS_" + s.name
    assert ms.Status.OK == 0 and ms.Status.ERR_OVERLAP == 7 and ms.Status.ERR_BOX == 17


def test_exception_text():
    e = ms.MagswimError(ms.Status.ERR_OVERLAP, "particles 0 and 1 touch")
    assert str(e) == "MS_ERR_OVERLAP: two particles touch or overlap: particles 0 and 1 touch"
    assert e.status is ms.Status.ERR_OVERLAP
    # a code this version does not know keeps its number
    u = ms.MagswimError(999)
    assert u.status == 999 and "unknown status" in str(u)


def test_the_page_shows_the_real_text():
    import os
    page = open(os.path.join(os.path.dirname(__file__), "..", "..", "docs", "python.md")).read()
    try:
        ms.Swimmer(bead_radius=-1)
    except ms.MagswimError as e:
        assert "\n    " + str(e) + "\n" in page
    else:
        raise AssertionError("a negative radius was accepted")


def test_version():
    import os
    from magswim import _config
    assert ms.__version__ == _config.VERSION and ms.__version__.count(".") == 2
    assert os.path.isfile(ms.library_path())
