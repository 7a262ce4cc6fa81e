from setuptools import find_packages, setup

package_name = "field_server"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="swarm-seek maintainers",
    maintainer_email="maintainers@swarm-seek.invalid",
    description="Ground-truth field and dynamics simulator and the batch reference simulator.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": ["simulator_node = field_server.simulator_node:main", "simulate_batch = field_server.batch_cli:main"]
    },
)
