import pytest
from checks import open_and_run
pytestmark = pytest.mark.browser

@pytest.mark.parametrize("nb", ["00_coordinate_systems", "03_the_hip"])
def test_shot(lab_page, lab_server, artifacts, nb):
    page = open_and_run(lab_page, lab_server, f"notebooks/{nb}.ipynb")
    page.wait_for_timeout(4000)
    for i, c in enumerate(page.locator(".jp-OutputArea-output canvas").all()[:3]):
        c.scroll_into_view_if_needed()
        page.wait_for_timeout(1500)
        (artifacts / f"tmp-{nb}-{i}.png").write_bytes(c.screenshot())
