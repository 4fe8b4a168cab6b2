"""Terminal image encoders: pure functions from an (H, W, 3) uint8 frame to the bytes a
terminal draws (kitty graphics protocol, sixel), and the detection of what a terminal
offers. No terminal I/O here except in ``detect.query_terminal``; no Textual."""
