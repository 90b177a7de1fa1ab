"""What several test modules share: the hand-written reference model of eq. (26)
(`helpers.model`), the cameras and pixel grids made by hand (`helpers.cameras`) and where
the large models live (`helpers.data`)."""
