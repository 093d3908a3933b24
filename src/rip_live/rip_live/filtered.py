"""
A subscription that DDS decimates before it arrives: a content filter on the sample's stamp.

The live view needs a 1 kHz topic at a few tens of Hz. A plain subscription, spun or not,
has DDS deliver every sample to the process (its receive thread then copies each into the
reader's history): that was most of the live node's CPU. A content-filtered subscription
announces its filter, and Fast DDS evaluates it on the writer's side, so a sample that does
not pass is never sent to this process at all. rclpy (Jazzy) does not expose content filters;
rcl does (rcl_subscription_options_set_content_filter_options), so this module makes the
subscription through rcl with ctypes, on an rclpy node, and takes its messages serialized.

The filter passes the samples whose stamp's nanoseconds fall in one of `windows_per_s`
windows of one sample period each, evenly spread over the second (the DDS SQL grammar has
comparisons, BETWEEN, AND and OR, no arithmetic, so "every n-th" is written as windows):
a window one period wide holds exactly one sample of a regular stream of that period,
whatever its phase. An RMW without content filtering refuses the subscription
(SubscriptionError); the caller falls back to a plain one.
"""

from __future__ import annotations

import ctypes

from rclpy.node import Node
from rclpy.qos import QoSProfile

from rip_live.errors import SubscriptionError

_RCL_RET_OK = 0
_RCL_RET_SUBSCRIPTION_TAKE_FAILED = 401
_OPTIONS_SIZE = 160   # rcl_subscription_options_t (Jazzy, 64-bit)
# byte offsets in rcl_subscription_options_t: its rmw_qos_profile_t comes first
_QOS_HISTORY, _QOS_DEPTH, _QOS_RELIABILITY, _QOS_DURABILITY = 0, 8, 16, 20
_QOS_AVOID_ROS_NAMESPACE = 80
_CONTENT_FILTER = 144   # rmw_subscription_options_t.content_filter_options


class _Options(ctypes.Structure):
    _fields_ = [('raw', ctypes.c_uint8 * _OPTIONS_SIZE)]


class _Allocator(ctypes.Structure):
    _fields_ = [('functions', ctypes.c_void_p * 4), ('state', ctypes.c_void_p)]


class _ErrorString(ctypes.Structure):   # rcutils_error_string_t
    _fields_ = [('text', ctypes.c_char * 1024)]


class _SerializedMessage(ctypes.Structure):   # rcutils_uint8_array_t
    _fields_ = [('buffer', ctypes.POINTER(ctypes.c_uint8)), ('buffer_length', ctypes.c_size_t),
                ('buffer_capacity', ctypes.c_size_t), ('allocator', _Allocator)]


def _library():
    rcl = ctypes.CDLL('librcl.so')
    rcl.rcl_subscription_get_default_options.restype = _Options
    rcl.rcl_get_zero_initialized_subscription.restype = ctypes.c_void_p
    rcl.rcl_subscription_options_set_content_filter_options.argtypes = [
        ctypes.c_char_p, ctypes.c_size_t, ctypes.POINTER(ctypes.c_char_p),
        ctypes.POINTER(_Options)]
    rcl.rcl_subscription_options_fini.argtypes = [ctypes.POINTER(_Options)]
    rcl.rcl_subscription_init.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_void_p,
                                          ctypes.c_void_p, ctypes.c_char_p,
                                          ctypes.POINTER(_Options)]
    rcl.rcl_subscription_fini.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_void_p]
    rcl.rcl_subscription_is_cft_enabled.argtypes = [ctypes.POINTER(ctypes.c_void_p)]
    rcl.rcl_subscription_is_cft_enabled.restype = ctypes.c_bool
    rcl.rcl_take_serialized_message.argtypes = [ctypes.POINTER(ctypes.c_void_p),
                                                ctypes.POINTER(_SerializedMessage),
                                                ctypes.c_void_p, ctypes.c_void_p]
    rcutils = ctypes.CDLL('librcutils.so')
    rcutils.rcutils_reset_error.restype = None
    rcutils.rcutils_get_error_string.restype = _ErrorString
    rcutils.rcutils_get_default_allocator.restype = _Allocator
    rcutils.rcutils_uint8_array_init.argtypes = [ctypes.POINTER(_SerializedMessage),
                                                 ctypes.c_size_t, ctypes.POINTER(_Allocator)]
    rcutils.rcutils_uint8_array_fini.argtypes = [ctypes.POINTER(_SerializedMessage)]
    return rcl, rcutils


def _type_support(msg_type) -> int:
    """Return the address of the message's rosidl_message_type_support_t."""
    msg_type.__class__.__import_type_support__()
    get = ctypes.pythonapi.PyCapsule_GetPointer
    get.restype, get.argtypes = ctypes.c_void_p, [ctypes.py_object, ctypes.c_char_p]
    return get(msg_type._TYPE_SUPPORT, None)


def windows(per_s: float, sample_rate: float) -> list[tuple[int, int]]:
    """
    Return the windows of the stamp filter: [(first, last) nanosecond of the second, ...].

    int(per_s) windows evenly spread over the second, each one sample period wide.
    """
    if not 1.0 <= per_s < sample_rate:
        raise ValueError(f'{per_s:g} windows a second need a sample rate above it, '
                         f'got {sample_rate:g} Hz')
    count = int(per_s)
    width = round(1e9 / sample_rate)
    return [(start, start + width - 1) for start in (round(i * 1e9 / count)
                                                     for i in range(count))]


def window_filter(field: str, per_s: float, sample_rate: float) -> str:
    """Return the DDS SQL filter passing the samples whose `field` (nanoseconds) is in windows."""
    return ' OR '.join(f'{field} BETWEEN {first} AND {last}'
                       for first, last in windows(per_s, sample_rate))


class FilteredSubscription:
    """A content-filtered subscription of an rclpy node, taken serialized; never spun."""

    _libs = None

    def __init__(self, node: Node, msg_type, topic: str, qos: QoSProfile,
                 filter_expression: str) -> None:
        if FilteredSubscription._libs is None:
            FilteredSubscription._libs = _library()
        self._rcl, self._rcutils = FilteredSubscription._libs
        self.node = node
        self.topic = topic
        options = self._rcl.rcl_subscription_get_default_options()
        raw = options.raw
        ctypes.c_int.from_buffer(raw, _QOS_HISTORY).value = qos.history.value
        ctypes.c_size_t.from_buffer(raw, _QOS_DEPTH).value = qos.depth
        ctypes.c_int.from_buffer(raw, _QOS_RELIABILITY).value = qos.reliability.value
        ctypes.c_int.from_buffer(raw, _QOS_DURABILITY).value = qos.durability.value
        ctypes.c_bool.from_buffer(raw, _QOS_AVOID_ROS_NAMESPACE).value = False
        self._check(self._rcl.rcl_subscription_options_set_content_filter_options(
            filter_expression.encode(), 0, None, ctypes.byref(options)),
            'setting the content filter')
        self._handle = ctypes.c_void_p(self._rcl.rcl_get_zero_initialized_subscription())
        ret = self._rcl.rcl_subscription_init(
            ctypes.byref(self._handle), node.handle.pointer, _type_support(msg_type),
            topic.encode(), ctypes.byref(options))
        if ret != _RCL_RET_OK:   # once made, the subscription owns the options' filter
            error = SubscriptionError(f'{topic}: cannot create the subscription: '
                                      f'{self._error()}')
            self._rcl.rcl_subscription_options_fini(ctypes.byref(options))
            raise error
        if not self._rcl.rcl_subscription_is_cft_enabled(ctypes.byref(self._handle)):
            self.destroy()
            raise SubscriptionError(f'{topic}: the RMW does not filter content')
        self._message = _SerializedMessage()
        allocator = self._rcutils.rcutils_get_default_allocator()
        if self._rcutils.rcutils_uint8_array_init(ctypes.byref(self._message), 512,
                                                  ctypes.byref(allocator)) != _RCL_RET_OK:
            self.destroy()
            raise SubscriptionError(f'{topic}: cannot allocate the message buffer')
        # made once: a take allocates nothing but the bytes it returns
        self._take_args = (ctypes.byref(self._handle), ctypes.byref(self._message), None, None)

    def _error(self) -> str:
        reason = self._rcutils.rcutils_get_error_string().text.decode(errors='replace')
        self._rcutils.rcutils_reset_error()
        return reason

    def _check(self, ret: int, what: str) -> None:
        if ret != _RCL_RET_OK:
            raise SubscriptionError(f'{self.topic}: {what} failed: {self._error()}')

    def take(self) -> bytes | None:
        """Return the newest serialized message not taken yet, or None."""
        ret = self._rcl.rcl_take_serialized_message(*self._take_args)
        if ret == _RCL_RET_SUBSCRIPTION_TAKE_FAILED:
            return None
        self._check(ret, 'taking a message')
        return ctypes.string_at(self._message.buffer, self._message.buffer_length)

    def destroy(self) -> None:
        """Finalize the subscription (before its node is destroyed) and free the buffer."""
        if self._handle.value:
            self._rcl.rcl_subscription_fini(ctypes.byref(self._handle), self.node.handle.pointer)
            self._handle = ctypes.c_void_p()
        message = getattr(self, '_message', None)
        if message is not None and message.buffer:
            self._rcutils.rcutils_uint8_array_fini(ctypes.byref(message))
