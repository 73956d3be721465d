"""Data sets that ship with the project (hand-written, small): see humanset."""
