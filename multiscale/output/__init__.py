"""Writers of the ring study's outputs: VTU states for ParaView, CSV curves, figures."""

from multiscale.output.vtu import read_state_vtu, write_state_vtu

__all__ = ["read_state_vtu", "write_state_vtu"]
