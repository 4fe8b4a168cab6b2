"""The open document (a kit and its song) edited through undoable commands; its recovery
files; opening whatever the user names."""
