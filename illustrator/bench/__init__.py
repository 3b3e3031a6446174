"""Speed against accuracy: the suites behind ``illustrate bench`` and the oracles they
(and the tests) measure the kernel against."""
