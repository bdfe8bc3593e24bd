"""The shipped CAN configuration moved onto two user-space buses in a test's
folder: shared by the can_loop tests that start stewartd and
stewart-drive-sim on `udp:` buses of their own."""
import os
import re


def on_udp_buses(base_config, out):
    """(text, buses): base_config's text with its [can] buses line replaced by
    two `udp:` buses in `out` and its platform_file made absolute (the
    configuration moves, its platform file stays); text is None when the file
    has no buses line (the caller fails, naming it)."""
    base = os.path.abspath(base_config)
    text = open(base).read()
    buses = [os.path.join(out, "bus0"), os.path.join(out, "bus1")]
    text, n = re.subn(r"^buses = .*$", f'buses = "udp:{buses[0]}, udp:{buses[1]}"', text, count=1, flags=re.M)
    if n != 1:
        return None, buses
    text = re.sub(r'^platform_file = "([^"]*)"',
                  lambda m: f'platform_file = "{os.path.join(os.path.dirname(base), m.group(1))}"', text, count=1, flags=re.M)
    return text, buses
