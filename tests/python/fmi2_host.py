"""A thin host over fmpy's low-level FMI 2.0 classes that records every log message."""

from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi1 import calloc, free

try:
    from fmpy.logging import addLoggerProxy
except ImportError:  # pragma: no cover
    addLoggerProxy = None


class Host:
    """One loaded FMU; `messages` collects (instance, status, category, message).

    fmpy's native logger proxy has one global slot: the Host created last receives the messages
    of every instance in the process. Tests that assert on messages create their Host right
    before the calls they check.
    """

    def __init__(self, path, instance_name="inst", unzip=None):
        self.md = read_model_description(path)
        self.unzip = unzip or extract(path)
        self.messages = []
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}

        def logger(env, name, status, category, message):
            self.messages.append((name.decode(), status, category.decode(), message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        if addLoggerProxy is not None:
            addLoggerProxy(byref(self.callbacks))
        self.instance_name = instance_name

    def slave(self, name=None, guid=None):
        s = FMU2Slave(
            guid=guid or self.md.guid,
            unzipDirectory=self.unzip,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name or self.instance_name,
        )
        return s

    def instantiate(self, name=None, logging_on=False, guid=None):
        s = self.slave(name, guid)
        s.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        return s

    def last(self):
        return self.messages[-1][3] if self.messages else ""

    def initialized(self, params=None, tolerance=None, name=None, logging_on=False):
        s = self.instantiate(name=name, logging_on=logging_on)
        s.setupExperiment(tolerance=tolerance, startTime=0.0)
        for k, v in (params or {}).items():
            self.set(s, k, v)
        s.enterInitializationMode()
        s.exitInitializationMode()
        return s

    def set(self, s, name, value):
        v = self.var[name]
        if v.type == "Real":
            s.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            s.setInteger([v.valueReference], [int(value)])
        elif v.type == "Boolean":
            s.setBoolean([v.valueReference], [bool(value)])
        else:
            raise ValueError(name)

    def get(self, s, name):
        v = self.var[name]
        if v.type == "Real":
            return s.getReal([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return s.getInteger([v.valueReference])[0]
        if v.type == "Boolean":
            return bool(s.getBoolean([v.valueReference])[0])
        raise ValueError(name)
