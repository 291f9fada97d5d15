"""The run time every learned method shares: the observation histories and the chunked execution of a
`ChunkPolicy` (docs/interfaces.md); a method's own run-time rule subclasses `ChunkRuntime`."""
